# app: the use cases the CLI and the service share (import, export, the clip operations) and
# the JSON views of every object. Over query/, db/, importers/ and exporters/.
add_library(motionkb_app
  blend_poses.cpp
  clip_output.cpp
  clip_show.cpp
  clip_views.cpp
  fit_steps.cpp
  json_views.cpp
  library_export.cpp
  library_import.cpp
  make_transition.cpp
  manage_groups.cpp
  manage_skeletons.cpp
  measure_quality.cpp
  plan_output.cpp
  plan_views.cpp
  retime_clip.cpp
  scene_document.cpp
  sample_clip.cpp
  search_library.cpp
  setting_spelling.cpp
  skeleton_reference.cpp
  stored_clip.cpp
  synthesize_locomotion.cpp
  tag_clips.cpp
)
target_link_libraries(motionkb_app PUBLIC motionkb_query motionkb_exporters motionkb_importers
                      motionkb_db)
