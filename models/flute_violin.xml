<!--
  The flute/violin scene of Sect. 8.5 (docs/architecture.md, "The flute/violin scenario"): the SIG robot, a room with a light
  background, and two flat black plates that the scenario moves (mocap bodies).

  Report frame (docs/architecture.md): origin at the midpoint of the two cameras at the zero pose,
  which is world (0.10, 0, 1.20); report x right = -world y, report y up = world z,
  report z forward = world x. Ground truth at the start, report frame (cm):
    violin (27, -38, 183)  ->  world (1.93, -0.27, 0.82)
    flute  (-123, -39, 183) ->  world (1.93,  1.23, 0.81)   outside the field of view at t = 0
  Plates face the robot: their faces are normal to world x.
-->
<mujoco model="flute_violin">
  <include file="sig.xml"/>

  <asset>
    <material name="wall" rgba="0.86 0.86 0.83 1" specular="0" shininess="0"/>
    <material name="floor" rgba="0.78 0.77 0.74 1" specular="0" shininess="0"/>
    <material name="plate_black" rgba="0.04 0.04 0.04 1" specular="0" shininess="0"/>
    <!-- Equilateral triangle of side 0.10 m in the plate's y-z plane, centroid at the origin,
         apex up, 1 cm thick. -->
    <mesh name="flute_triangle"
          vertex="-0.005 0 0.057735  -0.005 -0.05 -0.028868  -0.005 0.05 -0.028868
                   0.005 0 0.057735   0.005 -0.05 -0.028868   0.005 0.05 -0.028868"/>
  </asset>

  <worldbody>
    <light name="key" directional="true" pos="0 0 4" dir="0.4 -0.2 -1" diffuse="0.55 0.55 0.55"
           specular="0 0 0" castshadow="true"/>
    <light name="fill" directional="true" pos="0 0 4" dir="0.3 0.3 -1" diffuse="0.25 0.25 0.25"
           specular="0 0 0" castshadow="false"/>
    <!-- Room: 8 x 8 m floor, a back wall 3.5 m in front of the robot and side walls. -->
    <geom name="floor" type="plane" size="4 4 0.1" pos="0 0 0" material="floor" contype="0"
          conaffinity="0"/>
    <geom name="wall_back" type="box" size="0.05 4 1.5" pos="3.5 0 1.5" material="wall"
          contype="0" conaffinity="0"/>
    <geom name="wall_left" type="box" size="4 0.05 1.5" pos="0 3.5 1.5" material="wall"
          contype="0" conaffinity="0"/>
    <geom name="wall_right" type="box" size="4 0.05 1.5" pos="0 -3.5 1.5" material="wall"
          contype="0" conaffinity="0"/>

    <!-- The violin: a black square plate, 14 x 14 cm, 1 cm thick. -->
    <body name="violin" mocap="true" pos="1.93 -0.27 0.82">
      <geom name="violin_plate" type="box" size="0.005 0.07 0.07" material="plate_black"
            contype="0" conaffinity="0"/>
    </body>
    <!-- The flute: a black equilateral triangle plate of side 10 cm. -->
    <body name="flute" mocap="true" pos="1.93 1.23 0.81">
      <geom name="flute_plate" type="mesh" mesh="flute_triangle" material="plate_black"
            contype="0" conaffinity="0"/>
    </body>
  </worldbody>
</mujoco>
