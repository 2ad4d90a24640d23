<?xml version="1.0"?>
<ModularRobot name="Bad">
  <Module>
    <Joint>0</Joint>
    <Orientation><Roll>0</Roll><Pitch>0</Pitch><Yaw>0</Yaw></Orientation>
    <Connections>
      <front connectedTo="5" connector="back"/>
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
