# Generated Protobuf code: data model (soilsweep.proto) and wire protocol (protocol.proto).
set(SOILSWEEP_PROTO_FILES
  ${CMAKE_CURRENT_SOURCE_DIR}/soilsweep.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/protocol.proto
)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/soilsweep/proto)
add_library(soilsweep_proto STATIC)
protobuf_generate(TARGET soilsweep_proto LANGUAGE cpp PROTOS ${SOILSWEEP_PROTO_FILES}
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/soilsweep/proto)
target_include_directories(soilsweep_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(soilsweep_proto PUBLIC protobuf::libprotobuf)

# Spec handling on top of the generated code: load (text format / JSON), --set overrides by
# reflection, validation with field-naming errors, canonical text and job key.
add_library(soilsweep_spec STATIC
  spec/load.cpp
  spec/set.cpp
  spec/ranges.cpp
  spec/validate.cpp
  spec/canonical.cpp
)
target_compile_definitions(soilsweep_spec PRIVATE SOILSWEEP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(soilsweep_spec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# soilsweep_physics: dem/'s header-only Rayleigh-time formula (no engine link; docs/DESIGN.md).
target_link_libraries(soilsweep_spec PUBLIC soilsweep_proto soilsweep_physics PRIVATE soilsweep_flags)
