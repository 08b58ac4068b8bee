# The vehicle side. Each subfolder is one module with its own target (see localizer/README.md).
foreach(dir io radar slam client sim eval app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
