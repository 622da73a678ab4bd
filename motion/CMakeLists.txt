# motion: the motion model and its math (skeletons, clips, Euler angles, forward kinematics,
# B-splines and keyframes, joint limits, feet, gait analysis, names). No storage, no files.
add_library(motionkb_motion
  bspline.cpp
  clip.cpp
  clip_analysis.cpp
  euler.cpp
  feet.cpp
  foot_contacts.cpp
  forward_kinematics.cpp
  group_path.cpp
  joint_limits.cpp
  keyframe_clip.cpp
  motion_carrier.cpp
  names.cpp
  retarget.cpp
  rotation_spline.cpp
  skeleton.cpp
  skeleton_measures.cpp
)
target_link_libraries(motionkb_motion PUBLIC motionkb_base glm::glm)
