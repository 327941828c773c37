# tapeline::input — pen devices over libusb/HID, mouse fallback, record/replay. No Vulkan.
add_library(tapeline_input
  src/usb_devices.cpp
  src/hid_descriptor.cpp
  src/hid_recording.cpp)
add_library(tapeline::input ALIAS tapeline_input)
target_include_directories(tapeline_input PUBLIC include)
target_link_libraries(tapeline_input PUBLIC tl::expected PRIVATE PkgConfig::LIBUSB tapeline::warnings)
