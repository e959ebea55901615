# Headless simulator: scenes and loaders, Embree renderer, vehicle, episode, metrics.
# Depends on core only (never on map/frontier/planner), so it stays the ground truth.
stem_add_module(sim DEPS stem::core PRIVATE_DEPS embree assimp::assimp sdformat12::sdformat12 Threads::Threads)
