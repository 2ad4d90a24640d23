<?xml version="1.0"?>
<ModularRobot name="Bad">
  <Module>
    <Joint>0</Joint>
    <Connections>
      <front connectedTo="1" connector="back" orientation="1"/>
    </Connections>
  </Module>
  <Module>
    <Joint>1</Joint>
    <Connections>
      <back connectedTo="0" connector="front" orientation="1"/>
    </Connections>
  </Module>
</ModularRobot>
