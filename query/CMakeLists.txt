# query: search, match, blend, plan and sync over the db layer (depends on db/ only).
add_library(motionkb_query
  search.cpp
)
target_link_libraries(motionkb_query PUBLIC motionkb_db)
