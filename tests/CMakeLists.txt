include(GoogleTest)
# One folder of tests per concept; each adds its own executables and labels.
foreach(dir support sim common proto cli service report faults deploy security)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
