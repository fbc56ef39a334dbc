// Independent LAS reader for wearmap's tests: loads a LAS file with loaders.gl and prints what it
// decoded as one JSON line. Usage: node read_las.mjs FILE [rs|perf]
//   rs   (default) LAZRsLoader: LAS 1.0-1.4, point formats 0-10 (reads the 64-bit 1.4 point count)
//   perf LASLoader (laz-perf): LAS <= 1.3, point formats 0-3 only
import {readFileSync} from 'node:fs';
import {parse} from '@loaders.gl/core';
import {LASLoader, LAZRsLoader} from '@loaders.gl/las';

const [file, which = 'rs'] = process.argv.slice(2);
if (which === 'rs') {
  // Node's fetch cannot load file: URLs, so hand the wasm bytes to the initializer ourselves (the
  // package does not export this path, hence the file URL; it is the module LAZRsLoader imports).
  const dir = new URL('./node_modules/@loaders.gl/las/dist/libs/laz-rs-wasm/', import.meta.url);
  const {default: initLazRs} = await import(new URL('laz_rs_wasm.js', dir));
  await initLazRs({module_or_path: readFileSync(new URL('laz_rs_wasm_bg.wasm', dir))});
}
const loader = which === 'rs' ? LAZRsLoader : LASLoader;
const bytes = readFileSync(file);
const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
const mesh = await parse(buffer, loader, {worker: false, las: {fp64: true}});
const pos = mesh.attributes.POSITION.value;
const inten = mesh.attributes.intensity.value;
const n = mesh.header.vertexCount;
const point = (i) => [pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]];
const mins = [Infinity, Infinity, Infinity], maxs = [-Infinity, -Infinity, -Infinity];
for (let i = 0; i < n; ++i)
  for (let k = 0; k < 3; ++k) {
    mins[k] = Math.min(mins[k], pos[3 * i + k]);
    maxs[k] = Math.max(maxs[k], pos[3 * i + k]);
  }
const h = mesh.loaderData;
console.log(JSON.stringify({
  loader: which,
  version: h.versionAsString,
  format: h.pointsFormatId,
  count: n,
  first: n ? point(0) : null,
  last: n ? point(n - 1) : null,
  first_intensity: n ? inten[0] : null,
  last_intensity: n ? inten[n - 1] : null,
  mins,
  maxs,
  header_mins: h.mins,
  header_maxs: h.maxs,
}));
