cmake_minimum_required(VERSION 3.16)
project(walker_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/MidStance.msg"
  "msg/FootStrike.msg"
  "msg/Fall.msg"
  "msg/SlopeEstimate.msg"
  "msg/GaitReference.msg"
  "msg/StepCommand.msg"
  "msg/Disturbance.msg"
  "msg/DisturbanceOutcome.msg"
  "msg/HipTorque.msg"
  "msg/Terrain.msg"
  "msg/Contact.msg"
  "msg/PushOff.msg"
  "msg/RunEnd.msg"
  DEPENDENCIES std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
