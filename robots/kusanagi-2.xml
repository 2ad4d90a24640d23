<?xml version="1.0" encoding="UTF-8"?>
<!-- Kusanagi-2: two-module snake, front of module 0 bolted to the back of module 1. -->
<ModularRobot name="Kusanagi-2">
  <Module>
    <Joint>0</Joint>
    <Orientation><Roll>0</Roll><Pitch>0</Pitch><Yaw>0</Yaw></Orientation>
    <Connections>
      <front connectedTo="1" connector="back" orientation="0"/>
    </Connections>
  </Module>
  <Module>
    <Joint>1</Joint>
    <Orientation><Roll>0</Roll><Pitch>0</Pitch><Yaw>0</Yaw></Orientation>
    <Connections>
      <back connectedTo="0" connector="front" orientation="0"/>
    </Connections>
  </Module>
</ModularRobot>
