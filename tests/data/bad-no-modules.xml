<?xml version="1.0"?>
<ModularRobot name="Bad">
  <gaitTableFolder>gaits</gaitTableFolder>
</ModularRobot>
