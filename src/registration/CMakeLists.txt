wearmap_part(registration PUBLIC wearmap_core wearmap_preprocess PRIVATE TBB::tbb nanoflann::nanoflann)
