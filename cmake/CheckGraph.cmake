# Enforces the module graph of docs/DESIGN.md at configure time: a target that must not use a library
# fails the configure step if it links it, directly or through its dependencies.
function(soilsweep_collect_links target out)
  set(seen "")
  set(todo ${target})
  while(todo)
    list(POP_FRONT todo t)
    if(t IN_LIST seen OR NOT TARGET ${t})
      continue()
    endif()
    list(APPEND seen ${t})
    get_target_property(libs ${t} LINK_LIBRARIES)
    get_target_property(ilibs ${t} INTERFACE_LINK_LIBRARIES)
    foreach(l IN LISTS libs ilibs)
      if(l AND NOT l MATCHES "NOTFOUND$")
        string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" l "${l}")
        list(APPEND todo ${l})
        list(APPEND seen_libs ${l})
      endif()
    endforeach()
  endwhile()
  set(${out} ${seen_libs} PARENT_SCOPE)
endfunction()

function(soilsweep_forbid target)
  if(NOT TARGET ${target})
    return()
  endif()
  soilsweep_collect_links(${target} links)
  foreach(bad IN LISTS ARGN)
    foreach(l IN LISTS links)
      if(l MATCHES "${bad}")
        message(FATAL_ERROR "soilsweep: module graph violated: ${target} links ${l} (docs/DESIGN.md forbids it)")
      endif()
    endforeach()
  endforeach()
endfunction()

soilsweep_forbid(soilsweep_dem "zmq" "ZMQ" "SQLite" "sqlite" "protobuf" "soilsweep_proto" "soilsweep_db")
soilsweep_forbid(soilsweep_fitting "zmq" "ZMQ" "SQLite" "sqlite" "protobuf" "soilsweep_proto" "soilsweep_db" "soilsweep_dem" "nlohmann")
soilsweep_forbid(soilsweep_diagnose "zmq" "ZMQ" "SQLite" "sqlite" "protobuf" "soilsweep_proto" "soilsweep_db" "soilsweep_dem" "nlohmann")
# db/ stores the JobResult blob as received, so it may use the generated messages (soilsweep_proto),
# but not the spec library or any service module.
soilsweep_forbid(soilsweep_db "zmq" "ZMQ" "soilsweep_dem" "soilsweep_spec" "soilsweep_transport" "soilsweep_scheduler"
                 "soilsweep_worker")
# The spec library: the generated messages and dem/'s header-only formulas (soilsweep_physics), not the engine.
soilsweep_forbid(soilsweep_spec "soilsweep_dem$" "zmq" "ZMQ" "SQLite" "sqlite" "soilsweep_db" "soilsweep_transport"
                 "soilsweep_scheduler" "soilsweep_worker")
# Header-only formulas: they link nothing.
soilsweep_forbid(soilsweep_physics ".")
# Shared by both ends of a connection: ZeroMQ only.
soilsweep_forbid(soilsweep_transport "protobuf" "soilsweep_proto" "soilsweep_spec" "SQLite" "sqlite" "soilsweep_db"
                 "soilsweep_dem" "soilsweep_scheduler" "soilsweep_worker")
# Neither end of the worker protocol depends on the other.
soilsweep_forbid(soilsweep_scheduler "soilsweep_dem" "soilsweep_worker")
soilsweep_forbid(soilsweep_worker "SQLite" "sqlite" "soilsweep_db" "soilsweep_scheduler")
# analysis/ runs simulations only through the RunService that cli/ plugs in.
soilsweep_forbid(soilsweep_analysis "zmq" "ZMQ" "soilsweep_worker" "soilsweep_scheduler" "soilsweep_transport")
