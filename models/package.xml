<?xml version="1.0"?>
<package format="2">
  <name>isac_drake</name>
  <version>0.1.0</version>
  <description>Models of the ISAC humanoid (torso, right arm, hand with wrist F/T, proximity and touch sensors) and the pole it grasps.</description>
  <maintainer email="isac_drake@example.invalid">isac_drake developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
