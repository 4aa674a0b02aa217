#include "host/cl/cl_runtime.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "host/core/error.h"
#include "host/cl/kernel_source.h"

namespace dtvr {

const char* const kNoDeviceMessage =
    "no OpenCL device found: install an OpenCL driver, e.g. PoCL's CPU device "
    "(apt-get install pocl-opencl-icd), or check POCL_DEVICES / OCL_ICD_VENDORS";

std::string cl_error_text(const cl::Error& e) {
  return std::string("OpenCL error ") + std::to_string(e.err()) + " in " + e.what();
}

static std::string device_type_name(cl_device_type t) {
  if (t & CL_DEVICE_TYPE_GPU) return "GPU";
  if (t & CL_DEVICE_TYPE_CPU) return "CPU";
  if (t & CL_DEVICE_TYPE_ACCELERATOR) return "accelerator";
  return "other";
}

std::vector<DeviceInfo> list_devices() {
  std::vector<DeviceInfo> out;
  std::vector<cl::Platform> platforms;
  try {
    cl::Platform::get(&platforms);
  } catch (const cl::Error&) {
    return out;  // CL_PLATFORM_NOT_FOUND_KHR: no ICD at all
  }
  for (cl::Platform& p : platforms) {
    std::vector<cl::Device> devices;
    try {
      p.getDevices(CL_DEVICE_TYPE_ALL, &devices);
    } catch (const cl::Error&) {
      continue;  // a platform with no devices
    }
    for (cl::Device& d : devices) {
      DeviceInfo info;
      info.index = int(out.size());
      info.platform = p;
      info.device = d;
      info.platform_name = p.getInfo<CL_PLATFORM_NAME>();
      info.name = d.getInfo<CL_DEVICE_NAME>();
      info.type = device_type_name(d.getInfo<CL_DEVICE_TYPE>());
      info.version = d.getInfo<CL_DEVICE_VERSION>();
      info.driver = d.getInfo<CL_DRIVER_VERSION>();
      info.compute_units = d.getInfo<CL_DEVICE_MAX_COMPUTE_UNITS>();
      info.global_mem = d.getInfo<CL_DEVICE_GLOBAL_MEM_SIZE>();
      info.max_alloc = d.getInfo<CL_DEVICE_MAX_MEM_ALLOC_SIZE>();
      out.push_back(info);
    }
  }
  return out;
}

unsigned long long voxel_budget_bytes(const DeviceInfo& info) { return info.global_mem / 4 * 3; }

void check_brick_allocation(const DeviceInfo& info, int brick, unsigned long long bytes) {
  if (bytes <= info.max_alloc) return;
  const auto mib = [](unsigned long long b) { return std::to_string((b + (1 << 20) - 1) >> 20) + " MiB"; };
  throw Error("brick " + std::to_string(brick) + " needs " + mib(bytes) + " in one buffer, more than " + info.name +
              " allocates at once (" + mib(info.max_alloc) + "); split the volume into more bricks (--bricks)");
}

static std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

DeviceInfo select_device(const std::string& spec) {
  const std::vector<DeviceInfo> devices = list_devices();
  if (devices.empty()) throw Error(kNoDeviceMessage);
  if (spec.empty()) return devices.front();
  if (std::all_of(spec.begin(), spec.end(), ::isdigit)) {
    const size_t i = std::stoul(spec);
    if (i >= devices.size())
      throw Error("--device: index " + spec + " out of range (" + std::to_string(devices.size()) +
                  " devices; see `dtvr devices`)");
    return devices[i];
  }
  for (const DeviceInfo& d : devices)
    if (lower(d.name).find(lower(spec)) != std::string::npos || lower(d.type) == lower(spec))
      return d;
  throw Error("--device: no device matches \"" + spec + "\" (see `dtvr devices`)");
}

std::vector<DeviceInfo> select_devices(const std::string& specs) {
  std::vector<DeviceInfo> out;
  std::stringstream ss(specs);
  std::string one;
  while (std::getline(ss, one, ',')) out.push_back(select_device(one));
  if (out.empty()) out.push_back(select_device(""));
  return out;
}

ClDevice::ClDevice(const DeviceInfo& info) : info_(info) {
  try {
    context_ = cl::Context(info.device);
    queue_ = cl::CommandQueue(context_, info.device, CL_QUEUE_PROFILING_ENABLE);
  } catch (const cl::Error& e) {
    throw Error("cannot open OpenCL device " + info.name + ": " + cl_error_text(e));
  }
}

cl::Kernel ClDevice::kernel(const std::string& file, const std::string& options,
                            const std::string& kernel_name) {
  // Argument names for binding by name (host/cl/kernel_args.h); metadata only, the code
  // generated is the same.
  std::string all_options = "-cl-std=CL1.2 -cl-kernel-arg-info " + options;
  if (const char* extra = std::getenv("DTVR_CL_OPTIONS")) all_options += std::string(" ") + extra;
  const std::string key = file + "\n" + all_options;
  auto it = programs_.find(key);
  if (it == programs_.end()) {
    cl::Program program(context_, kernel_source(file));
    try {
      program.build({info_.device}, all_options.c_str());
    } catch (const cl::Error&) {
      std::string log;
      try {
        log = program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(info_.device);
      } catch (const cl::Error&) {
      }
      std::cerr << "---- OpenCL build log of " << file << " on " << info_.name << " ----\n"
                << log << "\n---- end of build log ----\n";
      throw Error("kernel build failed: " + file + " on " + info_.name + " (build log above)");
    }
    it = programs_.emplace(key, program).first;
  }
  try {
    return cl::Kernel(it->second, kernel_name.c_str());
  } catch (const cl::Error& e) {
    throw Error("kernel " + kernel_name + " not found in " + file + ": " + cl_error_text(e));
  }
}

double event_span_ms(const cl::Event& first, const cl::Event& last) {
  const cl_ulong start = first.getProfilingInfo<CL_PROFILING_COMMAND_START>();
  const cl_ulong end = last.getProfilingInfo<CL_PROFILING_COMMAND_END>();
  return end > start ? double(end - start) * 1e-6 : 0.0;
}

}  // namespace dtvr
