//! Motion abstraction: segmentation, stopping locations, typical trajectories, formations (thesis ch. 2.4.3).
