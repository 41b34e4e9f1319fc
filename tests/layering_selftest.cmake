# The layering check fails on a lower layer that includes a higher one: a tree of one
# plant_sim file that includes the drive iteration (CTest expects this script to fail).
set(tree ${WORK_DIR}/layering-selftest)
file(REMOVE_RECURSE ${tree})
file(WRITE ${tree}/plant_sim/bad.cpp "#include \"control/iterate/drive_iterator.hpp\"\n")
set(SOURCE_DIR ${tree})
include(${CMAKE_CURRENT_LIST_DIR}/layering.cmake)
