// Independent LZF codec for wearmap's tests (lzfjs, a direct port of liblzf's lzf_c.c / lzf_d.c).
// Usage: node lzf.mjs compress|decompress IN OUT
import {readFileSync, writeFileSync} from 'node:fs';
import {createRequire} from 'node:module';

const require = createRequire(import.meta.url);
const lzf = require('lzfjs');
const [mode, input, output] = process.argv.slice(2);
const data = readFileSync(input);
const out = mode === 'compress' ? lzf.compress(data) : lzf.decompress(data);
writeFileSync(output, Buffer.from(out));
