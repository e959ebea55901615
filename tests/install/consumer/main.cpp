// Loads a built-in scene and method preset from the installed data directory.
#include <iostream>

#include "stem/core/error.h"
#include "stem/planner/planner_config.h"
#include "stem/sim/scene_loader.h"

int main() try {
  const stem::sim::Scene scene = stem::sim::loadScene("earthquake");
  const stem::planner::PlannerConfig config = stem::planner::loadMethod("stem", scene.name);
  std::cout << "consumer: scene " << scene.name << ", " << scene.objects().size()
            << " objects, target " << scene.target_label << ", method " << config.method << "\n";
} catch (const stem::Error& e) {
  std::cerr << "consumer: error: " << e.what() << "\n";
  return 2;
}
