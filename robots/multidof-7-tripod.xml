<?xml version="1.0" encoding="UTF-8"?>
<!-- MultiDof-7-tripod (configuration ID 1): centre module 0, limbs 0-1-4 (tail), 0-2-5, 0-3-6. SPEC 3.2. -->
<ModularRobot name="MultiDof-7-tripod">
  <gaitTableFolder>../gaits/evolved</gaitTableFolder>
  <frequencyTable>../gaits/evolved/frequencies.txt</frequencyTable>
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
      <front connectedTo="6" connector="back" orientation="3"/>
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
  <Module>
    <Joint>6</Joint>
    <Orientation><Roll>90</Roll><Pitch>0</Pitch><Yaw>0</Yaw></Orientation>
    <Connections>
      <back connectedTo="3" connector="front" orientation="1"/>
    </Connections>
  </Module>
</ModularRobot>
