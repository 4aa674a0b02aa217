<?xml version='1.0'?>
<!DOCTYPE platform SYSTEM "https://simgrid.org/simgrid.dtd">
<!-- Written by bench/platforms/make_platforms.py; see docs/simulation.md. -->
<platform version="4.1">
  <config>
    <prop id="smpi/host-speed" value="1Gf"/>
    <prop id="smpi/test" value="0"/>
  </config>
  <zone id="world" routing="Full">
    <cluster id="gpu_25gbe" prefix="node-" suffix="" radical="0-1023" speed="1Gf" bw="3.125GBps" lat="5us"
             topology="FAT_TREE" topo_parameters="2;32,32;1,32;1,1" loopback_bw="100GBps" loopback_lat="0.1us">
      <prop id="dtvr/eye-items-per-s" value="7.04379e+10"/>
      <prop id="dtvr/light-items-per-s" value="1.26246e+11"/>
      <prop id="dtvr/launch-us" value="5"/>
      <prop id="dtvr/eye-samples-per-s" value="9.07416e+09"/>
      <prop id="dtvr/light-samples-per-s" value="6.47466e+09"/>
    </cluster>
  </zone>
</platform>
