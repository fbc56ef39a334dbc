wearmap_part(sim PUBLIC wearmap_core wearmap_io PRIVATE TBB::tbb yaml-cpp)
