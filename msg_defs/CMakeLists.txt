cmake_minimum_required(VERSION 3.8)
project(compass_walker_msgs)

if(CMAKE_COMPILER_IS_GNUCXX OR CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_compile_options(-Wall -Wextra -Wpedantic)
endif()

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)

# Every msg/*.msg and srv/*.srv is an interface (CONFIGURE_DEPENDS: a new file
# re-runs the configure step on the next build).  The .msg files are also
# shipped as package data of the Python package compass_walker
# (compass_walker/msg/*.msg, mapped by ../setup.py), where the rosbag2 writer
# reads them: msg/ is the single source of truth.
file(GLOB interface_files RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/msg/*.msg"
  "${CMAKE_CURRENT_SOURCE_DIR}/srv/*.srv")
list(SORT interface_files)

rosidl_generate_interfaces(${PROJECT_NAME}
  ${interface_files}
  DEPENDENCIES std_msgs
)

ament_export_dependencies(rosidl_default_runtime)

ament_package()
