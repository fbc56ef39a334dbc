wearmap_part(core PRIVATE TBB::tbb)
