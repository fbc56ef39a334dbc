wearmap_part(report PUBLIC wearmap_core wearmap_eval PRIVATE PkgConfig::DEFLATE nlohmann_json::nlohmann_json)
