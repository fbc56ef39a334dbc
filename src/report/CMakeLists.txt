wearmap_part(report PUBLIC wearmap_core wearmap_eval PRIVATE PNG::PNG nlohmann_json::nlohmann_json)
