wearmap_part(preprocess PUBLIC wearmap_core PRIVATE TBB::tbb nanoflann::nanoflann)
