<?xml version="1.0"?>
<ModularRobot name="Bad">
  <Module>
    <Joint>0</Joint>
    <Orientation><Roll>0</Roll><Pitch>0</Pitch><Yaw>0</Yaw></Orientation>
    <Connections>
      <front connectedTo="1" connector="back" orientation="0"/>
      <back connectedTo="1" connector="front"/>
    </Connections>
  </Module>
  <Module>
    <Joint>1</Joint>
    <Orientation><Roll>0</Roll><Pitch>0</Pitch><Yaw>0</Yaw></Orientation>
    <Connections>
      <front connectedTo="0" connector="back"/>
      <back connectedTo="0" connector="front" orientation="0"/>
    </Connections>
  </Module>
</ModularRobot>
