wearmap_part(mapping PUBLIC wearmap_core wearmap_io wearmap_preprocess wearmap_registration wearmap_eval wearmap_report
             PRIVATE TBB::tbb nlohmann_json::nlohmann_json yaml-cpp)
