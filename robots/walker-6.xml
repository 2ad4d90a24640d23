<?xml version="1.0" encoding="UTF-8"?>
<!-- Walker-6: an asymmetric walker, none of the thesis robots: the tripod with its left limb cut to one
     module (limbs 0-1-4, 0-2-5 and 0-3). The thesis protocol would take it for the tripod (its head hears
     three legs); the tree protocol recognises it. Its gait is in gaits/tree. -->
<ModularRobot name="Walker-6">
  <gaitTableFolder>../gaits/tree</gaitTableFolder>
  <Module>
    <Joint>0</Joint>
    <Orientation><Roll>0</Roll><Pitch>0</Pitch><Yaw>180</Yaw></Orientation>
    <Connections>
      <right connectedTo="2" connector="back" orientation="3"/>
      <back connectedTo="1" connector="back" orientation="1"/>
      <left connectedTo="3" connector="back" orientation="1"/>
    </Connections>
  </Module>
  <Module>
    <Joint>1</Joint>
    <Orientation><Roll>0</Roll><Pitch>90</Pitch><Yaw>0</Yaw></Orientation>
    <Connections>
      <front connectedTo="4" connector="back" orientation="3"/>
      <back connectedTo="0" connector="back" orientation="1"/>
    </Connections>
  </Module>
  <Module>
    <Joint>2</Joint>
    <Orientation><Roll>-90</Roll><Pitch>0</Pitch><Yaw>90</Yaw></Orientation>
    <Connections>
      <front connectedTo="5" connector="back" orientation="3"/>
      <back connectedTo="0" connector="right" orientation="1"/>
    </Connections>
  </Module>
  <Module>
    <Joint>3</Joint>
    <Orientation><Roll>90</Roll><Pitch>0</Pitch><Yaw>-90</Yaw></Orientation>
    <Connections>
      <back connectedTo="0" connector="left" orientation="1"/>
    </Connections>
  </Module>
  <Module>
    <Joint>4</Joint>
    <Orientation><Roll>0</Roll><Pitch>0</Pitch><Yaw>0</Yaw></Orientation>
    <Connections>
      <back connectedTo="1" connector="front" orientation="1"/>
    </Connections>
  </Module>
  <Module>
    <Joint>5</Joint>
    <Orientation><Roll>-90</Roll><Pitch>0</Pitch><Yaw>0</Yaw></Orientation>
    <Connections>
      <back connectedTo="2" connector="front" orientation="1"/>
    </Connections>
  </Module>
</ModularRobot>
