<ModularRobot name="snake-with-a-leg">
  <Module>
    <Joint>0</Joint>
    <Connections><front connectedTo="1" connector="back" orientation="0"/></Connections>
  </Module>
  <Module>
    <Joint>1</Joint>
    <Connections>
      <back connectedTo="0" connector="front"/>
      <right connectedTo="2" connector="back" orientation="1"/>
    </Connections>
  </Module>
  <Module>
    <Joint>2</Joint>
    <Connections><back connectedTo="1" connector="right"/></Connections>
  </Module>
</ModularRobot>
