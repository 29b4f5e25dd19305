cmake_minimum_required(VERSION 3.8)
project(rocket_sim_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(action_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/WindProfile.msg"
  "msg/FlightEvent.msg"
  "msg/Ellipse.msg"
  "msg/LandingStatistics.msg"
  "msg/Altitude.msg"
  "msg/DeployCommand.msg"
  "msg/AirBrakesCommand.msg"
  "msg/LoopTick.msg"
  "msg/LoopAck.msg"
  "srv/SampleWindProfiles.srv"
  "action/RunMonteCarlo.action"
  DEPENDENCIES std_msgs geometry_msgs builtin_interfaces action_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
