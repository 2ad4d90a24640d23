<?xml version="1.0"?>
<ModularRobot name="Bad">
  <Module>
    <Joint>0</Joint>
    <Connections>
      <front connectedTo="1" connector="back" orientation="0"/>
    </Connections>
  </Module>
  <Module>
    <Joint>1</Joint>
    <Connections>
      <back connectedTo="0" connector="front"/>
      <front connectedTo="2" connector="back"/>
    </Connections>
  </Module>
  <Module>
    <Joint>2</Joint>
    <Connections>
      <back connectedTo="1" connector="front"/>
    </Connections>
  </Module>
</ModularRobot>
