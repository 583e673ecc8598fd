<!--
Planar stickman: a walker-style humanoid (x-z plane) with a head and two two-segment arms.

Conventions follow dm_control's walker: every limb hinge turns about -y, so a positive angle swings the
distal segment forwards (+x, the way the body faces). Hence hip flexion, shoulder flexion and elbow
flexion are positive, knee flexion and ankle plantarflexion negative. Only body-floor contacts are
simulated (as in walker); instead, arms (y = +-.17), legs (y = +-.07) and the torso lie in y planes far
enough apart that limbs pass beside each other and the torso without interpenetrating.
The welded pelvis, head and hand bodies carry no joints; they exist for shape and for the observation
layout (15 bodies x 2 orientation entries + height + 13 velocities = 44).
-->
<mujoco model="planar stickman">
  <include file="./common/visual.xml"/>
  <include file="./common/skybox.xml"/>
  <include file="./common/materials.xml"/>

  <option timestep="0.0025"/>

  <statistic extent="2" center="0 0 1"/>

  <default>
    <joint damping=".1" armature="0.01" limited="true" solimplimit="0 .99 .01"/>
    <geom contype="1" conaffinity="0" friction=".7 .1 .1"/>
    <motor ctrlrange="-1 1" ctrllimited="true"/>
    <default class="stickman">
      <geom material="self" type="capsule"/>
      <joint axis="0 -1 0"/>
      <default class="left">
        <geom material="effector"/>
      </default>
    </default>
  </default>

  <worldbody>
    <geom name="floor" type="plane" conaffinity="1" size="250 .8 .2" material="grid" zaxis="0 0 1"/>
    <body name="torso" pos="0 0 1.25" childclass="stickman">
      <light name="light" pos="0 0 2" mode="trackcom"/>
      <camera name="side" pos="0 -3.2 .7" euler="70 0 0" mode="trackcom"/>
      <camera name="back" pos="-3.2 0 .7" xyaxes="0 -1 0 1 0 3" mode="trackcom"/>
      <joint name="rootz" axis="0 0 1" type="slide" limited="false" armature="0" damping="0"/>
      <joint name="rootx" axis="1 0 0" type="slide" limited="false" armature="0" damping="0"/>
      <joint name="rooty" axis="0 1 0" type="hinge" limited="false" armature="0" damping="0"/>
      <geom name="torso" fromto="0 0 -.2 0 0 .2" size=".08"/>
      <body name="head" pos="0 0 .34">
        <geom name="head" type="sphere" size=".09"/>
      </body>
      <body name="pelvis" pos="0 0 -.29">
        <geom name="pelvis" fromto="0 -.06 0 0 .06 0" size=".07"/>
      </body>

      <body name="right_upper_arm" pos="0 -.17 .17">
        <joint name="right_shoulder" range="-70 180"/>
        <geom name="right_upper_arm" fromto="0 0 0 0 0 -.28" size=".035"/>
        <body name="right_lower_arm" pos="0 0 -.28">
          <joint name="right_elbow" range="0 150"/>
          <geom name="right_lower_arm" fromto="0 0 0 0 0 -.25" size=".03"/>
          <body name="right_hand" pos="0 0 -.25">
            <geom name="right_hand" type="sphere" pos="0 0 -.02" size=".04"/>
          </body>
        </body>
      </body>
      <body name="left_upper_arm" pos="0 .17 .17" childclass="left">
        <joint name="left_shoulder" range="-70 180"/>
        <geom name="left_upper_arm" fromto="0 0 0 0 0 -.28" size=".035"/>
        <body name="left_lower_arm" pos="0 0 -.28">
          <joint name="left_elbow" range="0 150"/>
          <geom name="left_lower_arm" fromto="0 0 0 0 0 -.25" size=".03"/>
          <body name="left_hand" pos="0 0 -.25">
            <geom name="left_hand" type="sphere" pos="0 0 -.02" size=".04"/>
          </body>
        </body>
      </body>

      <body name="right_thigh" pos="0 -.07 -.32">
        <joint name="right_hip" range="-40 120"/>
        <geom name="right_thigh" fromto="0 0 0 0 0 -.43" size=".05"/>
        <body name="right_shin" pos="0 0 -.43">
          <joint name="right_knee" range="-150 0"/>
          <geom name="right_shin" fromto="0 0 0 0 0 -.42" size=".04"/>
          <body name="right_foot" pos="0 0 -.42">
            <joint name="right_ankle" range="-50 30"/>
            <geom name="right_foot" fromto="-.04 0 -.03 .14 0 -.03" size=".04"/>
          </body>
        </body>
      </body>
      <body name="left_thigh" pos="0 .07 -.32" childclass="left">
        <joint name="left_hip" range="-40 120"/>
        <geom name="left_thigh" fromto="0 0 0 0 0 -.43" size=".05"/>
        <body name="left_shin" pos="0 0 -.43">
          <joint name="left_knee" range="-150 0"/>
          <geom name="left_shin" fromto="0 0 0 0 0 -.42" size=".04"/>
          <body name="left_foot" pos="0 0 -.42">
            <joint name="left_ankle" range="-50 30"/>
            <geom name="left_foot" fromto="-.04 0 -.03 .14 0 -.03" size=".04"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <sensor>
    <subtreelinvel name="torso_subtreelinvel" body="torso"/>
  </sensor>

  <actuator>
    <motor name="right_shoulder" joint="right_shoulder" gear="40"/>
    <motor name="right_elbow" joint="right_elbow" gear="30"/>
    <motor name="left_shoulder" joint="left_shoulder" gear="40"/>
    <motor name="left_elbow" joint="left_elbow" gear="30"/>
    <motor name="right_hip" joint="right_hip" gear="120"/>
    <motor name="right_knee" joint="right_knee" gear="80"/>
    <motor name="right_ankle" joint="right_ankle" gear="30"/>
    <motor name="left_hip" joint="left_hip" gear="120"/>
    <motor name="left_knee" joint="left_knee" gear="80"/>
    <motor name="left_ankle" joint="left_ankle" gear="30"/>
  </actuator>
</mujoco>
