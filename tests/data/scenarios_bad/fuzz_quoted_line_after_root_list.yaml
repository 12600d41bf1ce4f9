# expect: 5 - does not continue the document above
# yaml-cpp 0.7 (YAML::LoadAll) looped forever, allocating, on a top-level list followed by a
# quoted line and a comma; the loader reads at most two documents.
- name: stray_quoted_line
"of the map",
