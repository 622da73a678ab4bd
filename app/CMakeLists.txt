# app: the use cases the CLI and the service share (import, export, the clip operations) and
# the JSON views of every object. Over query/, db/, importers/ and exporters/.
add_library(motionkb_app
  clip_output.cpp
  clip_show.cpp
  clip_views.cpp
  fit_steps.cpp
  json_views.cpp
  library_export.cpp
  library_import.cpp
  make_transition.cpp
  measure_quality.cpp
  retime_clip.cpp
  scene_document.cpp
  sample_clip.cpp
  setting_spelling.cpp
  stored_clip.cpp
  synthesize_locomotion.cpp
)
target_link_libraries(motionkb_app PUBLIC motionkb_query motionkb_exporters motionkb_importers
                      motionkb_db)
