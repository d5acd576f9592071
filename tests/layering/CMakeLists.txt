# The layering rule of ARCHITECTURE.md on the source tree (includes and links), and the
# check's own test that it finds planted breaches.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME layering_check
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/layering_check.py
                 ${PROJECT_SOURCE_DIR})
add_test(NAME layering_check_self_test
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/layering_check.py --self-test)
