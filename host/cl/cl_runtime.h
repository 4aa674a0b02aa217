// OpenCL plumbing: finding devices, one context and profiling queue per device, and
// building programs from the embedded kernel sources with their defines (cached per
// device and option string, as CLBlast keys its cache on everything that changes the code).
#pragma once
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <CL/opencl.hpp>

namespace dtvr {

struct DeviceInfo {
  int index = 0;  // position in list_devices(), across all platforms
  cl::Platform platform;
  cl::Device device;
  std::string name, platform_name, type, version, driver;
  unsigned compute_units = 0;
  unsigned long long global_mem = 0, max_alloc = 0;
};

// The bytes of brick voxels a device may hold at once when the user sets no cap: three
// quarters of its global memory, the rest left for the light, eye and framelet buffers,
// the kernels and the driver. Over it, bricks stream (released and uploaded again)
// instead of failing: a volume larger than a GPU's memory still renders (issue #14).
unsigned long long voxel_budget_bytes(const DeviceInfo& info);
// Throws dtvr::Error, naming the brick and the device, when `bytes` of one brick's
// voxels cannot be one buffer on it (CL_DEVICE_MAX_MEM_ALLOC_SIZE): more bricks help.
void check_brick_allocation(const DeviceInfo& info, int brick, unsigned long long bytes);

// Every device of every platform. Empty when there is no platform (no ICD installed).
std::vector<DeviceInfo> list_devices();
// Picks a device by index ("1") or by a case-insensitive substring of its name or type;
// "" picks the first. Throws dtvr::Error with SPEC §5's line when there is none.
DeviceInfo select_device(const std::string& spec);
// As select_device, for a comma-separated list ("0,1", "basic,pthread").
std::vector<DeviceInfo> select_devices(const std::string& specs);

// The line printed when no OpenCL device exists.
extern const char* const kNoDeviceMessage;

class ClDevice {
 public:
  explicit ClDevice(const DeviceInfo& info);
  const DeviceInfo& info() const { return info_; }
  cl::Context& context() { return context_; }
  cl::CommandQueue& queue() { return queue_; }
  // Held by code that may share this device's queue among threads (pass 3's
  // compositing participants): PoCL's basic device deadlocks on concurrent commands.
  std::mutex& mutex() { return mutex_; }
  // Kernel `kernel_name` from kernel file `file` built with `options` (e.g. defines),
  // and with its argument names (-cl-kernel-arg-info), which KernelArgs binds by.
  // A failed build prints the device's build log to stderr and throws dtvr::Error.
  cl::Kernel kernel(const std::string& file, const std::string& options,
                    const std::string& kernel_name);

 private:
  DeviceInfo info_;
  cl::Context context_;
  cl::CommandQueue queue_;
  std::map<std::string, cl::Program> programs_;
  std::mutex mutex_;
};

// Duration of a profiled command range in ms: from `first` starting to `last` ending.
double event_span_ms(const cl::Event& first, const cl::Event& last);

// Message of an OpenCL error, with the failing call and code.
std::string cl_error_text(const cl::Error& e);

}  // namespace dtvr
