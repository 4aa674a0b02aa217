<?xml version='1.0'?>
<!DOCTYPE platform SYSTEM "https://simgrid.org/simgrid.dtd">
<!-- The 2-core development VM as one host: every rank runs on it and shares its two cores,
     and messages between ranks cross its loopback (Open MPI's shared memory, through dtvr's
     communicator). Where each number comes from: docs/simulation.md#this-machine. -->
<platform version="4.1">
  <config>
    <!-- 1 Gf is this machine's core: SMPI's measured host code (compositing, wire
         encoding) runs at the speed it ran here. -->
    <prop id="smpi/host-speed" value="1Gf"/>
    <prop id="smpi/test" value="0"/>
    <!-- The loopback below is calibrated as it is: no size-dependent SMPI factors. -->
    <prop id="smpi/bw-factor" value="0:1"/>
    <prop id="smpi/lat-factor" value="0:1"/>
  </config>
  <zone id="this_machine" routing="Full">
    <host id="vm" speed="1Gf" core="2">
      <!-- PoCL, one thread a rank (POCL_MAX_PTHREAD_COUNT=1): bench/sim/calibrate.py; a
           kernel's time is its work-items / items-per-s + samples / samples-per-s -->
      <prop id="dtvr/eye-items-per-s" value="6.133e+07"/>
      <prop id="dtvr/light-items-per-s" value="1.994e+08"/>
      <prop id="dtvr/eye-samples-per-s" value="1.342e+07"/>
      <prop id="dtvr/light-samples-per-s" value="1.548e+07"/>
      <prop id="dtvr/launch-us" value="69.22"/>
    </host>
    <!-- dtvr-pingpong: one-way latency of a small message, bandwidth of large ones -->
    <link id="loopback" bandwidth="1.31GBps" latency="1.337us" sharing_policy="SHARED"/>
    <route src="vm" dst="vm"><link_ctn id="loopback"/></route>
  </zone>
</platform>
