<?xml version='1.0'?>
<!DOCTYPE platform SYSTEM "https://simgrid.org/simgrid.dtd">
<!-- The 2-core development VM as one host: every rank runs on it and shares its cores,
     and messages between ranks cross its loopback (Open MPI's shared memory, through dtvr's
     communicator). Where each number comes from: docs/simulation.md#this-machine.
     This file models the VM as ONE core at the speed of one process alone (validate.py
     --one-core): this VM runs one process's kernels about 2x faster alone than each of two
     at once, so that is what its two cores give dtvr's ranks; it meets the validation's
     30% at 1-4 ranks where this_machine.xml (two cores at the speed of each of two) misses
     1 and 2 ranks (docs/simulation.md#validation). -->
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
    <host id="vm" speed="1Gf" core="1">
      <!-- PoCL, one thread a rank (POCL_MAX_PTHREAD_COUNT=1): bench/sim/calibrate.py; a
           kernel's time is its work-items / items-per-s + samples / samples-per-s -->
      <prop id="dtvr/eye-items-per-s" value="3.186e+08"/>
      <prop id="dtvr/light-items-per-s" value="6.672e+08"/>
      <prop id="dtvr/eye-samples-per-s" value="2.01e+07"/>
      <prop id="dtvr/light-samples-per-s" value="2.367e+07"/>
      <prop id="dtvr/launch-us" value="38.78"/>
    </host>
    <!-- dtvr-pingpong: one-way latency of a small message, bandwidth of large ones -->
    <link id="loopback" bandwidth="1.02GBps" latency="1.347us" sharing_policy="SHARED"/>
    <route src="vm" dst="vm"><link_ctn id="loopback"/></route>
  </zone>
</platform>
