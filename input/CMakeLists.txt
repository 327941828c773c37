# tapeline::input — pen devices over libusb/HID, mouse fallback, record/replay. No Vulkan.
add_library(tapeline_input
  src/usb_devices.cpp
  src/hid_descriptor.cpp
  src/hid_recording.cpp
  src/pen_events.cpp
  src/pen_stream.cpp
  src/wacom_protocol4.cpp
  src/replay.cpp
  src/display_mapping.cpp
  src/wacom_hid.cpp
  src/glfw_mouse.cpp)
add_library(tapeline::input ALIAS tapeline_input)
target_include_directories(tapeline_input PUBLIC include)
find_package(Threads REQUIRED)
target_link_libraries(tapeline_input PUBLIC tl::expected Threads::Threads
  PRIVATE PkgConfig::LIBUSB glfw nlohmann_json::nlohmann_json tapeline::warnings)
