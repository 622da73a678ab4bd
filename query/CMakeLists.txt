# query: search, match, blend, plan and sync over the db layer. Its first sources arrive with
# the analysis and blending work; until then the target only carries the dependency on db.
add_library(motionkb_query INTERFACE)
target_link_libraries(motionkb_query INTERFACE motionkb_db)
