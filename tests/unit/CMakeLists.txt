# Unit tests: the pieces one at a time (materials, one contact's forces, walls, neighbour lists,
# the world's bookkeeping, the time step, stages, the readers and writers).
demmat_gtest(demmat_unit_tests SOURCES test_materials.cpp test_contact_law.cpp test_walls.cpp test_neighbor.cpp
             test_world.cpp test_time_step.cpp test_stage_runner.cpp)

# ParaView output, read back through VTK (check_vtk_output.py, needs python3-vtk9), and
# checkpoint files.
demmat_gtest(demmat_io_tests SOURCES test_vtk_output.cpp test_checkpoint.cpp)

# STL mesh reader: ASCII/binary detection, error messages, walls, random-bytes robustness.
demmat_gtest(demmat_stl_tests SOURCES test_stl_reader.cpp)

# Scenario files: parsing, overrides, generators and bad input.
demmat_gtest(demmat_scenario_tests SOURCES test_scenario.cpp)

# Mesh walls: a mesh or a tool of several faces is one wall, contacts per closest feature.
demmat_gtest(demmat_mesh_tests SOURCES test_mesh_wall.cpp)

# Walls that turn and move along profiles: closed forms, omega x r, axis torque, a drum.
demmat_gtest(demmat_wall_motion_tests SOURCES test_wall_motion.cpp)

demmat_skip_missing_laws()
