# query: search, blending, transitions, retiming and synthesis over the store and the motion model.
add_library(motionkb_query
  pose.cpp
  foot_planting.cpp
  locomotion_blend.cpp
  motion_quality.cpp
  path_curve.cpp
  path_motion.cpp
  path_run.cpp
  plan.cpp
  phase.cpp
  retime.cpp
  scene.cpp
  scene_measures.cpp
  scene_sync.cpp
  scene_timing.cpp
  search.cpp
  start_stop.cpp
  step_control.cpp
  synthesis.cpp
  transition.cpp
)
target_link_libraries(motionkb_query PUBLIC motionkb_db motionkb_motion)
