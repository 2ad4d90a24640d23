<?xml version="1.0" encoding="UTF-8"?>
<!-- MultiDof-7-tripod after it lost its tail limb (modules 1 and 4 of multidof-7-tripod.xml): the
     centre module and the two side limbs, in the tripod's orientations. The tripod's module i is
     module 0, 1, 2, 3, 4 here for i = 0, 2, 3, 5, 6. The tree protocol gives it the configuration
     the tripod's remaining modules discover after `T detach 0 back` (docs: README, Scenarios). -->
<ModularRobot name="MultiDof-7-tripod-no-tail">
  <Module>
    <Joint>0</Joint>
    <Orientation><Roll>0</Roll><Pitch>0</Pitch><Yaw>180</Yaw></Orientation>
    <Connections>
      <right connectedTo="1" connector="back" orientation="3"/>
      <left connectedTo="2" connector="back" orientation="1"/>
    </Connections>
  </Module>
  <Module>
    <Joint>1</Joint>
    <Orientation><Roll>-90</Roll><Pitch>0</Pitch><Yaw>90</Yaw></Orientation>
    <Connections>
      <front connectedTo="3" connector="back" orientation="3"/>
      <back connectedTo="0" connector="right" orientation="1"/>
    </Connections>
  </Module>
  <Module>
    <Joint>2</Joint>
    <Orientation><Roll>90</Roll><Pitch>0</Pitch><Yaw>-90</Yaw></Orientation>
    <Connections>
      <front connectedTo="4" connector="back" orientation="3"/>
      <back connectedTo="0" connector="left" orientation="1"/>
    </Connections>
  </Module>
  <Module>
    <Joint>3</Joint>
    <Orientation><Roll>-90</Roll><Pitch>0</Pitch><Yaw>0</Yaw></Orientation>
    <Connections>
      <back connectedTo="1" connector="front" orientation="1"/>
    </Connections>
  </Module>
  <Module>
    <Joint>4</Joint>
    <Orientation><Roll>90</Roll><Pitch>0</Pitch><Yaw>0</Yaw></Orientation>
    <Connections>
      <back connectedTo="2" connector="front" orientation="1"/>
    </Connections>
  </Module>
</ModularRobot>
