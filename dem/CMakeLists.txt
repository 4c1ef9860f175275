# soilsweep dem module (see docs/DESIGN.md): the DEM engine. No ZeroMQ, SQLite or Protobuf here.

# Header-only formulas of the engine that modules which may not link it use too (the spec library's
# validation): the Rayleigh time and the stability limit (physics/include/soilsweep/dem/rayleigh.hpp).
# Links nothing (cmake/CheckGraph.cmake).
add_library(soilsweep_physics INTERFACE)
target_include_directories(soilsweep_physics INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/physics/include)

add_library(soilsweep_dem STATIC
  src/bed.cpp
  src/checkpoint.cpp
  src/bed_file.cpp
  src/bevameter.cpp
  src/clump.cpp
  src/config.cpp
  src/contact/kernels.cpp
  src/integrate/rotation_batch.cpp
  src/contact/params.cpp
  src/forces.cpp
  src/lammps_data.cpp
  src/neighbor.cpp
  src/verify_bodies.cpp
  src/verify_contact.cpp
  src/world.cpp
)
target_include_directories(soilsweep_dem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(soilsweep_dem PUBLIC OpenMP::OpenMP_CXX soilsweep_physics PRIVATE soilsweep_flags spdlog::spdlog)
# The force loop is the hot path: let the compiler contract multiply-adds (still deterministic
# for a given binary and thread count).
target_compile_options(soilsweep_dem PRIVATE $<$<CONFIG:Release>:-O3>)
# The batched contact loop (forces.cpp, pair_forces_batched; its kernels in contact/kernels.cpp) and the
# clumps' batched rotation (integrate/rotation_batch.cpp) vectorise only when sqrt need not set
# errno and a masked division may be speculated: neither flag changes a computed value (no
# reassociation, no contraction beyond the target's default), so the results stay bit-identical.
set_source_files_properties(src/forces.cpp src/contact/kernels.cpp src/integrate/rotation_batch.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
# The AVX-512 tier (contact/kernels.hpp: the kernels, batch_wide.hpp: the distance phase and gather, the batched rotation) has multiply-add instructions that the generic build's
# other code lacks: no contraction in that file, so that both tiers compute what the unbatched loop does.
# (A SOILSWEEP_NATIVE build contracts everywhere, as before: its results may round differently anyway.)
if(NOT SOILSWEEP_NATIVE)
  set_property(SOURCE src/forces.cpp src/contact/kernels.cpp src/integrate/rotation_batch.cpp APPEND PROPERTY COMPILE_OPTIONS "-ffp-contract=off")
endif()
