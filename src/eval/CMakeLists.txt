wearmap_part(eval PUBLIC wearmap_core wearmap_preprocess wearmap_io PRIVATE TBB::tbb nanoflann::nanoflann)
