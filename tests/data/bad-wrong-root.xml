<?xml version="1.0"?>
<Robot name="Bad">
  <Module>
    <Joint>0</Joint>
    <Orientation><Roll>0</Roll><Pitch>0</Pitch><Yaw>0</Yaw></Orientation>
    <Connections>
    </Connections>
  </Module>
</Robot>
