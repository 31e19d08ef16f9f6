<!--
  The flute/violin scene of Sect. 8.5 in a furnished, textured room: the same robot, the same
  two plates (the violin's square, the flute's triangle, mocap bodies at the same places as in
  flute_violin.xml), and a room as a camera would see it: a plank floor with a rug, plastered
  walls with a skirting board, a framed picture, a bookshelf with books, a table and a chair, a
  floor lamp and a plant. Every texture is one of MuJoCo's procedural ones (checker, gradient,
  flat with random marks), so the model needs no image files: on planes (floor, walls, rug,
  picture) and on the furniture's boards, which are meshes/board.obj (a cube with texture
  coordinates on every face) scaled to each board's size. The furniture stands where a room
  would have it, not behind the plates' paths (the scenario moves the violin 90 cm left). The
  furniture's bodies are mocap bodies, so that a scenario can place and turn them as objects
  (docs/scenario-format.md, "Objects and sounds"); where none does, they stand as given here.

  Report frame (docs/architecture.md) and the plates' ground truth: as flute_violin.xml.
  World frame: x ahead of the robot, y left, z up; the robot stands at the origin.
-->
<mujoco model="flute_violin_room">
  <include file="sig.xml"/>

  <asset>
    <!-- Plaster: an off-white with sparse darker specks (a few grey levels). -->
    <texture name="plaster" type="2d" builtin="flat" width="512" height="512"
             rgb1="0.84 0.83 0.79" mark="random" random="0.03" markrgb="0.76 0.75 0.71"/>
    <material name="wall" texture="plaster" texrepeat="1 1" texuniform="true" specular="0"
              shininess="0"/>
    <!-- Planks: a checker of two close browns, stretched into boards of 1.0 x 0.2 m (a repeat
         holds 2 x 2 boards; texuniform: repeats per metre). -->
    <texture name="planks" type="2d" builtin="checker" width="512" height="512"
             rgb1="0.55 0.41 0.28" rgb2="0.50 0.37 0.25" mark="random" random="0.02"
             markrgb="0.42 0.31 0.21"/>
    <material name="floor" texture="planks" texrepeat="0.5 2.5" texuniform="true" specular="0"
              shininess="0"/>
    <!-- A rug: a woven-looking checker of red and a darker red. -->
    <texture name="rug" type="2d" builtin="checker" width="256" height="256"
             rgb1="0.55 0.18 0.16" rgb2="0.48 0.15 0.14" mark="edge" markrgb="0.62 0.52 0.35"/>
    <material name="rug" texture="rug" texrepeat="6 6" texuniform="true" specular="0"
              shininess="0"/>
    <!-- The picture: a landscape-like gradient in a dark frame. -->
    <texture name="picture" type="2d" builtin="gradient" width="256" height="256"
             rgb1="0.35 0.52 0.70" rgb2="0.30 0.45 0.22"/>
    <material name="picture" texture="picture" specular="0" shininess="0"/>
    <material name="frame" rgba="0.22 0.16 0.10 1" specular="0" shininess="0"/>
    <material name="skirting" rgba="0.93 0.93 0.91 1" specular="0" shininess="0"/>
    <!-- Wood of the furniture: a gradient of two close browns with darker specks, on boards
         that are meshes with texture coordinates (a box primitive's side faces would streak a
         2D texture); each face holds the texture once (MuJoCo 2.2's texrepeat does not apply
         to a mesh's own coordinates). -->
    <texture name="grain" type="2d" builtin="gradient" width="256" height="256"
             rgb1="0.48 0.32 0.20" rgb2="0.40 0.26 0.15" mark="random" random="0.03"
             markrgb="0.32 0.20 0.11"/>
    <material name="wood" texture="grain" specular="0.1" shininess="0.1"/>
    <!-- The chair's cover: blue-grey with lighter flecks. -->
    <texture name="weave" type="2d" builtin="flat" width="256" height="256"
             rgb1="0.30 0.34 0.40" mark="random" random="0.08" markrgb="0.36 0.40 0.46"/>
    <material name="fabric" texture="weave" specular="0" shininess="0"/>
    <!-- Boards: the unit cube with texture coordinates, scaled to each board (full sizes, m). -->
    <mesh name="shelf_side" file="meshes/board.obj" scale="0.3 0.02 1.8"/>
    <mesh name="shelf_back" file="meshes/board.obj" scale="0.01 0.8 1.8"/>
    <mesh name="shelf_board" file="meshes/board.obj" scale="0.3 0.78 0.02"/>
    <mesh name="shelf_top" file="meshes/board.obj" scale="0.3 0.82 0.02"/>
    <mesh name="table_top" file="meshes/board.obj" scale="0.6 1.0 0.04"/>
    <mesh name="table_leg" file="meshes/board.obj" scale="0.05 0.05 0.72"/>
    <mesh name="chair_seat" file="meshes/board.obj" scale="0.42 0.42 0.04"/>
    <mesh name="chair_back" file="meshes/board.obj" scale="0.04 0.42 0.44"/>
    <material name="book_red" rgba="0.55 0.12 0.10 1" specular="0" shininess="0"/>
    <material name="book_blue" rgba="0.14 0.22 0.45 1" specular="0" shininess="0"/>
    <material name="book_green" rgba="0.16 0.36 0.20 1" specular="0" shininess="0"/>
    <material name="book_cream" rgba="0.82 0.76 0.60 1" specular="0" shininess="0"/>
    <material name="metal" rgba="0.60 0.60 0.58 1" specular="0.3" shininess="0.3"/>
    <material name="shade" rgba="0.92 0.88 0.76 1" specular="0" shininess="0"/>
    <material name="pot" rgba="0.62 0.34 0.22 1" specular="0" shininess="0"/>
    <material name="leaves" rgba="0.20 0.40 0.16 1" specular="0" shininess="0"/>
    <material name="plate_black" rgba="0.04 0.04 0.04 1" specular="0" shininess="0"/>
    <!-- Equilateral triangle of side 0.10 m in the plate's y-z plane, centroid at the origin,
         apex up, 1 cm thick (as in flute_violin.xml). -->
    <mesh name="flute_triangle"
          vertex="-0.005 0 0.057735  -0.005 -0.05 -0.028868  -0.005 0.05 -0.028868
                   0.005 0 0.057735   0.005 -0.05 -0.028868   0.005 0.05 -0.028868"/>
    <!-- The lamp's shade: a truncated cone (8 sides). -->
    <mesh name="lamp_shade"
          vertex=" 0.10 0 0   0.0707 0.0707 0   0 0.10 0   -0.0707 0.0707 0
                  -0.10 0 0  -0.0707 -0.0707 0   0 -0.10 0   0.0707 -0.0707 0
                   0.17 0 0.22   0.12 0.12 0.22   0 0.17 0.22   -0.12 0.12 0.22
                  -0.17 0 0.22  -0.12 -0.12 0.22   0 -0.17 0.22   0.12 -0.12 0.22"/>
  </asset>

  <worldbody>
    <light name="key" directional="true" pos="0 0 4" dir="0.4 -0.2 -1" diffuse="0.55 0.55 0.55"
           specular="0 0 0" castshadow="true"/>
    <light name="fill" directional="true" pos="0 0 4" dir="0.3 0.3 -1" diffuse="0.25 0.25 0.25"
           specular="0 0 0" castshadow="false"/>

    <!-- Room: 8 x 8 m floor, a back wall 3.5 m in front of the robot and side walls. -->
    <geom name="floor" type="plane" size="4 4 0.1" pos="0 0 0" material="floor" contype="0"
          conaffinity="0"/>
    <!-- Walls as planes facing the room (a 2D texture lies flat on a plane; on a box's side
         faces MuJoCo stretches it into streaks). A plane's normal is its local +z. -->
    <geom name="wall_back" type="plane" size="1.5 4 0.1" pos="3.45 0 1.5" euler="0 -90 0"
          material="wall" contype="0" conaffinity="0"/>
    <geom name="wall_left" type="plane" size="4 1.5 0.1" pos="0 3.45 1.5" euler="90 0 0"
          material="wall" contype="0" conaffinity="0"/>
    <geom name="wall_right" type="plane" size="4 1.5 0.1" pos="0 -3.45 1.5" euler="-90 0 0"
          material="wall" contype="0" conaffinity="0"/>
    <geom name="skirting_back" type="box" size="0.01 3.45 0.05" pos="3.44 0 0.05"
          material="skirting" contype="0" conaffinity="0"/>
    <geom name="skirting_left" type="box" size="3.5 0.01 0.05" pos="0 3.44 0.05"
          material="skirting" contype="0" conaffinity="0"/>
    <geom name="skirting_right" type="box" size="3.5 0.01 0.05" pos="0 -3.44 0.05"
          material="skirting" contype="0" conaffinity="0"/>

    <!-- A rug in front of the plates, 2.4 x 1.6 m, 5 mm thick. -->
    <geom name="rug" type="plane" size="0.8 1.2 0.1" pos="2.0 0.3 0.003" material="rug"
          contype="0" conaffinity="0"/>

    <!-- A framed picture on the back wall, left of centre, 0.8 x 0.5 m. -->
    <geom name="picture_frame" type="box" size="0.012 0.44 0.29" pos="3.435 0.9 1.45"
          material="frame" contype="0" conaffinity="0"/>
    <geom name="picture" type="plane" size="0.25 0.40 0.1" pos="3.42 0.9 1.45" euler="0 -90 0"
          material="picture" contype="0" conaffinity="0"/>

    <!-- A bookshelf against the back wall on the right: 0.8 m wide, 1.8 m high, 0.3 m deep,
         four shelves with books. -->
    <body name="bookshelf" mocap="true" pos="3.29 -1.9 0">
      <geom name="shelf_side_l" type="mesh" mesh="shelf_side" pos="0 0.4 0.9" material="wood"
            contype="0" conaffinity="0"/>
      <geom name="shelf_side_r" type="mesh" mesh="shelf_side" pos="0 -0.4 0.9" material="wood"
            contype="0" conaffinity="0"/>
      <geom name="shelf_back" type="mesh" mesh="shelf_back" pos="0.145 0 0.9" material="wood"
            contype="0" conaffinity="0"/>
      <geom name="shelf_0" type="mesh" mesh="shelf_board" pos="0 0 0.05" material="wood"
            contype="0" conaffinity="0"/>
      <geom name="shelf_1" type="mesh" mesh="shelf_board" pos="0 0 0.48" material="wood"
            contype="0" conaffinity="0"/>
      <geom name="shelf_2" type="mesh" mesh="shelf_board" pos="0 0 0.91" material="wood"
            contype="0" conaffinity="0"/>
      <geom name="shelf_3" type="mesh" mesh="shelf_board" pos="0 0 1.34" material="wood"
            contype="0" conaffinity="0"/>
      <geom name="shelf_top" type="mesh" mesh="shelf_top" pos="0 0 1.79" material="wood"
            contype="0" conaffinity="0"/>
      <!-- Books on the lower shelves: spines 2-5 cm wide, 20-30 cm high. -->
      <geom name="book_0" type="box" size="0.1 0.02 0.12" pos="0.02 0.33 0.18" material="book_red"
            contype="0" conaffinity="0"/>
      <geom name="book_1" type="box" size="0.1 0.015 0.14" pos="0.02 0.28 0.20"
            material="book_blue" contype="0" conaffinity="0"/>
      <geom name="book_2" type="box" size="0.1 0.025 0.11" pos="0.02 0.22 0.17"
            material="book_cream" contype="0" conaffinity="0"/>
      <geom name="book_3" type="box" size="0.1 0.02 0.13" pos="0.02 0.15 0.19"
            material="book_green" contype="0" conaffinity="0"/>
      <geom name="book_4" type="box" size="0.1 0.018 0.12" pos="0.02 0.09 0.18"
            material="book_red" contype="0" conaffinity="0"/>
      <geom name="book_5" type="box" size="0.1 0.02 0.14" pos="0.02 -0.2 0.63"
            material="book_blue" contype="0" conaffinity="0"/>
      <geom name="book_6" type="box" size="0.1 0.025 0.12" pos="0.02 -0.25 0.61"
            material="book_cream" contype="0" conaffinity="0"/>
      <geom name="book_7" type="box" size="0.1 0.02 0.13" pos="0.02 -0.31 0.62"
            material="book_green" contype="0" conaffinity="0"/>
      <geom name="book_8" type="box" size="0.1 0.03 0.11" pos="0.02 0.25 1.03"
            material="book_red" contype="0" conaffinity="0"/>
      <geom name="book_9" type="box" size="0.1 0.02 0.13" pos="0.02 0.19 1.05"
            material="book_cream" contype="0" conaffinity="0"/>
    </body>

    <!-- A table with a chair on the left, beyond the flute: top 1.0 x 0.6 m at 0.74 m. -->
    <body name="table" mocap="true" pos="2.9 2.85 0">
      <geom name="table_top" type="mesh" mesh="table_top" pos="0 0 0.74" material="wood"
            contype="0" conaffinity="0"/>
      <geom name="table_leg_0" type="mesh" mesh="table_leg" pos="0.25 0.45 0.36"
            material="wood" contype="0" conaffinity="0"/>
      <geom name="table_leg_1" type="mesh" mesh="table_leg" pos="0.25 -0.45 0.36"
            material="wood" contype="0" conaffinity="0"/>
      <geom name="table_leg_2" type="mesh" mesh="table_leg" pos="-0.25 0.45 0.36"
            material="wood" contype="0" conaffinity="0"/>
      <geom name="table_leg_3" type="mesh" mesh="table_leg" pos="-0.25 -0.45 0.36"
            material="wood" contype="0" conaffinity="0"/>
    </body>
    <body name="chair" mocap="true" pos="2.35 2.75 0" euler="0 0 20">
      <geom name="chair_seat" type="mesh" mesh="chair_seat" pos="0 0 0.45" material="fabric"
            contype="0" conaffinity="0"/>
      <geom name="chair_back" type="mesh" mesh="chair_back" pos="-0.2 0 0.69" material="fabric"
            contype="0" conaffinity="0"/>
      <geom name="chair_leg_0" type="cylinder" size="0.015 0.22" pos="0.18 0.18 0.22"
            material="metal" contype="0" conaffinity="0"/>
      <geom name="chair_leg_1" type="cylinder" size="0.015 0.22" pos="0.18 -0.18 0.22"
            material="metal" contype="0" conaffinity="0"/>
      <geom name="chair_leg_2" type="cylinder" size="0.015 0.22" pos="-0.18 0.18 0.22"
            material="metal" contype="0" conaffinity="0"/>
      <geom name="chair_leg_3" type="cylinder" size="0.015 0.22" pos="-0.18 -0.18 0.22"
            material="metal" contype="0" conaffinity="0"/>
    </body>

    <!-- A floor lamp between the violin and the bookshelf, 1.6 m high. -->
    <body name="lamp" mocap="true" pos="3.1 -1.05 0">
      <geom name="lamp_base" type="cylinder" size="0.13 0.01" pos="0 0 0.01" material="metal"
            contype="0" conaffinity="0"/>
      <geom name="lamp_pole" type="cylinder" size="0.012 0.7" pos="0 0 0.72" material="metal"
            contype="0" conaffinity="0"/>
      <geom name="lamp_shade" type="mesh" mesh="lamp_shade" pos="0 0 1.4" material="shade"
            contype="0" conaffinity="0"/>
    </body>

    <!-- A plant in a pot on the far right. -->
    <body name="plant" mocap="true" pos="2.6 -2.9 0">
      <geom name="plant_pot" type="cylinder" size="0.14 0.16" pos="0 0 0.16" material="pot"
            contype="0" conaffinity="0"/>
      <geom name="plant_leaves" type="ellipsoid" size="0.28 0.28 0.4" pos="0 0 0.7"
            material="leaves" contype="0" conaffinity="0"/>
    </body>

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
