<ModularRobot name="TestRobot">
  <simulationFile>../../data/models/REPY-2.1/Kusanagi-2.env.xml</simulationFile>
  <gaitTableFolder>../../data/gait tables/</gaitTableFolder>
  <frequencyTable>../../data/gait tables/frequencies.txt</frequencyTable>
  <serialPort>/dev/ttyUSB0</serialPort>
  <IDs>
    <ID>83506</ID>
  </IDs>
  <Module>
    <Joint>0</Joint>
    <Connections>
      <front connectedTo="1" connector="Back" orientation="0"></front>
    </Connections>
    <Orientation>
      <Roll>0</Roll>
      <Pitch>0</Pitch>
      <Yaw>0</Yaw>
    </Orientation>
  </Module>
  <Module>
    <Joint>1</Joint>
    <Connections>
      <Back connectedTo="0" connector="FRONT" orientation="0"></Back>
    </Connections>
    <Orientation>
      <Roll>0</Roll>
      <Pitch>0</Pitch>
      <Yaw>0</Yaw>
    </Orientation>
  </Module>
</ModularRobot>
