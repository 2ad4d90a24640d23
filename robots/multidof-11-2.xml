<?xml version="1.0" encoding="UTF-8"?>
<!-- MultiDof-11-2 (configuration ID 0): spine 0-1-4, limbs 0-2-7, 0-3-8, 4-5-9, 4-6-10. SPEC 3.2. -->
<ModularRobot name="MultiDof-11-2">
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
      <front connectedTo="7" connector="back" orientation="3"/>
      <back connectedTo="0" connector="right" orientation="1"/>
    </Connections>
  </Module>
  <Module>
    <Joint>3</Joint>
    <Orientation><Roll>90</Roll><Pitch>0</Pitch><Yaw>-90</Yaw></Orientation>
    <Connections>
      <front connectedTo="8" connector="back" orientation="3"/>
      <back connectedTo="0" connector="left" orientation="1"/>
    </Connections>
  </Module>
  <Module>
    <Joint>4</Joint>
    <Orientation><Roll>0</Roll><Pitch>0</Pitch><Yaw>0</Yaw></Orientation>
    <Connections>
      <right connectedTo="5" connector="back" orientation="1"/>
      <back connectedTo="1" connector="front" orientation="1"/>
      <left connectedTo="6" connector="back" orientation="3"/>
    </Connections>
  </Module>
  <Module>
    <Joint>5</Joint>
    <Orientation><Roll>-90</Roll><Pitch>0</Pitch><Yaw>90</Yaw></Orientation>
    <Connections>
      <front connectedTo="9" connector="back" orientation="3"/>
      <back connectedTo="4" connector="right" orientation="3"/>
    </Connections>
  </Module>
  <Module>
    <Joint>6</Joint>
    <Orientation><Roll>90</Roll><Pitch>0</Pitch><Yaw>-90</Yaw></Orientation>
    <Connections>
      <front connectedTo="10" connector="back" orientation="3"/>
      <back connectedTo="4" connector="left" orientation="3"/>
    </Connections>
  </Module>
  <Module>
    <Joint>7</Joint>
    <Orientation><Roll>-90</Roll><Pitch>0</Pitch><Yaw>0</Yaw></Orientation>
    <Connections>
      <back connectedTo="2" connector="front" orientation="1"/>
    </Connections>
  </Module>
  <Module>
    <Joint>8</Joint>
    <Orientation><Roll>90</Roll><Pitch>0</Pitch><Yaw>0</Yaw></Orientation>
    <Connections>
      <back connectedTo="3" connector="front" orientation="1"/>
    </Connections>
  </Module>
  <Module>
    <Joint>9</Joint>
    <Orientation><Roll>-90</Roll><Pitch>0</Pitch><Yaw>0</Yaw></Orientation>
    <Connections>
      <back connectedTo="5" connector="front" orientation="1"/>
    </Connections>
  </Module>
  <Module>
    <Joint>10</Joint>
    <Orientation><Roll>90</Roll><Pitch>0</Pitch><Yaw>0</Yaw></Orientation>
    <Connections>
      <back connectedTo="6" connector="front" orientation="1"/>
    </Connections>
  </Module>
</ModularRobot>
