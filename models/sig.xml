<!--
  SIG upper-torso humanoid (Lourens, Nakadai, Okuno, Kitano; docs/model.md).

  Frames follow REP-103 (x forward, y left, z up). At the zero pose the robot faces +x.
  Every dimension, limit and rate of the robot lives in this file; C++ code reads them from the
  compiled model (joint ranges, actuator ranges, sites, cameras) and from the <custom> numerics
  below. docs/model.md is the table of these values and the reasoning behind them.

  Kinematic chain (all positions in metres, relative to the parent body):
    base (fixed pedestal, top at z = 0.50)
      torso             pos (0 0 0.50)     joint body_yaw   axis +z       range -90..90 deg
        neck            pos (0 0 0.55)     joint neck_pan   axis +z       range -45..45 deg
                                           joint neck_tilt  axis -y       range -30..20 deg (+ = up)
                                           joint neck_roll  axis +x       range -20..20 deg
          head          pos (0 0 0.15)     cover: sphere of radius 0.09 m (head centre z = 1.20)
            cam_left    pos (0.10  0.0325 0) joint cam_left_pan  axis +z  range -30..30 deg
                                             joint cam_left_tilt axis -y  range -15..15 deg (+ = up)
            cam_right   pos (0.10 -0.0325 0) same joints for the right camera
  Stereo baseline: 0.065 m (cam_left.y - cam_right.y). The lenses sit 1 cm in front of the cover.
  Microphones (sites in the head body): external on the cover surface at y = +-0.09
  (spacing b = 0.18 m), internal 1 cm inside the shell at y = +-0.08.

  Angles: positive pan turns the gaze left (counter-clockwise seen from above); positive tilt
  raises it. Report-frame azimuth H_alpha (positive right) is therefore minus the total pan.
-->
<mujoco model="sig">
  <compiler angle="degree" autolimits="true"/>
  <!-- 1 ms steps keep the stiff position servos (time constant 10 ms) and the stoppers stable. -->
  <!-- No gravity: the real servos have integral action that cancels the links' weight, and nothing
       else in the scene is dynamic (the plates are kinematic mocap bodies). -->
  <option timestep="0.001" gravity="0 0 0" integrator="Euler"/>

  <visual>
    <!-- Off-screen buffer: large enough for two 640x480 cameras side by side and for 1280x960. -->
    <global offwidth="1280" offheight="960" fovy="45"/>
    <quality shadowsize="4096" offsamples="4"/>
    <map znear="0.005" zfar="50"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.45 0.45 0.45" specular="0.1 0.1 0.1"/>
  </visual>

  <custom>
    <!-- Speed limits of the position servos (docs/model.md: 60 deg/s for the body DOFs).
         The camera pan/tilt heads are EVI-G20-like: 80 deg/s is assumed, the data sheet's
         range being "up to about 100". Units: deg/s. -->
    <numeric name="speed_limit_deg_s:body_yaw" data="60"/>
    <numeric name="speed_limit_deg_s:neck_pan" data="60"/>
    <numeric name="speed_limit_deg_s:neck_tilt" data="60"/>
    <numeric name="speed_limit_deg_s:neck_roll" data="60"/>
    <numeric name="speed_limit_deg_s:cam_left_pan" data="80"/>
    <numeric name="speed_limit_deg_s:cam_left_tilt" data="80"/>
    <numeric name="speed_limit_deg_s:cam_right_pan" data="80"/>
    <numeric name="speed_limit_deg_s:cam_right_tilt" data="80"/>
    <!-- Zoom: field of view 45 x 34 deg at wide (fovy of the <camera> elements below), 3x
         optical zoom: fovy(z) = 2 atan(tan(fovy_wide / 2) / z) for z in [1, zoom_max].
         zoom_rate is how fast the zoom factor moves (factor per second). -->
    <numeric name="zoom_max" data="3"/>
    <numeric name="zoom_rate_per_s" data="2"/>
    <!-- Default image size of the NTSC cameras (pixels) and frame rate (Hz). -->
    <numeric name="camera_resolution" data="640 480"/>
    <numeric name="camera_frame_rate_hz" data="30"/>
    <!-- Head cover (shell) radius in metres; the external microphones sit on its surface. -->
    <numeric name="cover_radius_m" data="0.09"/>
    <!-- A joint is "moving" while its speed exceeds this (deg/s) or its servo set-point slews. -->
    <numeric name="moving_threshold_deg_s" data="0.5"/>
  </custom>

  <default>
    <default class="robot">
      <geom contype="0" conaffinity="0" group="1"/>
      <!-- Stoppers: stiff joint-limit constraints (time constant 4 ms) so that a hit is an impact. -->
      <joint type="hinge" limited="true" solreflimit="0.004 1" solimplimit="0.95 0.99 0.001"/>
      <!-- Position servos: kp = armature / tau^2 and damping = 2 sqrt(kp armature) for a
           critically damped tracking time constant tau = 10 ms. The armature (reflected inertia
           of the geared DC motors) dominates the links' own inertia, so the tuning holds in any
           pose. ctrlrange exceeds the joint range by 2 deg of over-travel: a set-point at the
           limit drives the joint onto its stopper, as a real servo would. forcerange is the
           motor's peak torque: enough to hold the speed limit against the damping (damping x
           speed limit) and to press onto a stopper with kp x over-travel without saturating. -->
      <default class="body_dof">
        <joint armature="0.5" damping="100"/>
        <position kp="5000" forcerange="-400 400"/>
      </default>
      <default class="neck_dof">
        <joint armature="0.05" damping="10"/>
        <position kp="500" forcerange="-40 40"/>
      </default>
      <default class="camera_dof">
        <joint armature="0.005" damping="1"/>
        <position kp="50" forcerange="-4 4"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="sig_white" rgba="0.92 0.92 0.90 1" specular="0.2"/>
    <material name="sig_grey" rgba="0.45 0.47 0.50 1" specular="0.3"/>
    <material name="sig_dark" rgba="0.12 0.12 0.13 1" specular="0.5"/>
  </asset>

  <worldbody>
    <body name="base" childclass="robot">
      <geom name="pedestal" type="cylinder" size="0.12 0.25" pos="0 0 0.25" material="sig_grey"/>
      <body name="torso" pos="0 0 0.50">
        <joint name="body_yaw" class="body_dof" axis="0 0 1" range="-90 90"/>
        <geom name="torso" type="box" size="0.12 0.18 0.25" pos="0 0 0.25" material="sig_white"
              mass="10"/>
        <body name="neck" pos="0 0 0.55">
          <joint name="neck_pan" class="neck_dof" axis="0 0 1" range="-45 45"/>
          <joint name="neck_tilt" class="neck_dof" axis="0 -1 0" range="-30 20"/>
          <joint name="neck_roll" class="neck_dof" axis="1 0 0" range="-20 20"/>
          <geom name="neck" type="cylinder" size="0.03 0.05" pos="0 0 0.05" material="sig_grey"
                mass="0.5"/>
          <body name="head" pos="0 0 0.15">
            <geom name="cover" type="sphere" size="0.09" material="sig_white" mass="2"/>
            <site name="mic_ext_left" pos="0 0.09 0" size="0.006" rgba="0.9 0.2 0.2 1"/>
            <site name="mic_ext_right" pos="0 -0.09 0" size="0.006" rgba="0.2 0.2 0.9 1"/>
            <site name="mic_int_left" pos="0 0.08 0" size="0.004" rgba="0.9 0.5 0.5 1"/>
            <site name="mic_int_right" pos="0 -0.08 0" size="0.004" rgba="0.5 0.5 0.9 1"/>
            <body name="cam_left" pos="0.10 0.0325 0">
              <joint name="cam_left_pan" class="camera_dof" axis="0 0 1" range="-30 30"/>
              <joint name="cam_left_tilt" class="camera_dof" axis="0 -1 0" range="-15 15"/>
              <!-- Housing behind the lens, outside the camera's view. -->
              <geom name="cam_left_housing" type="box" size="0.02 0.012 0.012" pos="-0.022 0 0"
                    material="sig_dark" mass="0.2"/>
              <!-- MuJoCo cameras look along their -z axis: xyaxes makes image right = -y and
                   image up = +z, so the optical axis is +x. fovy = 34 deg at wide. -->
              <camera name="left" pos="0 0 0" xyaxes="0 -1 0 0 0 1" fovy="34"/>
            </body>
            <body name="cam_right" pos="0.10 -0.0325 0">
              <joint name="cam_right_pan" class="camera_dof" axis="0 0 1" range="-30 30"/>
              <joint name="cam_right_tilt" class="camera_dof" axis="0 -1 0" range="-15 15"/>
              <geom name="cam_right_housing" type="box" size="0.02 0.012 0.012" pos="-0.022 0 0"
                    material="sig_dark" mass="0.2"/>
              <camera name="right" pos="0 0 0" xyaxes="0 -1 0 0 0 1" fovy="34"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- ctrlrange is in radians (the compiler's angle="degree" does not convert it): each is the
         joint range plus the 2 deg over-travel, e.g. body_yaw +-92 deg = +-1.605703 rad. -->
    <position name="body_yaw" joint="body_yaw" class="body_dof" ctrlrange="-1.605703 1.605703"/>
    <position name="neck_pan" joint="neck_pan" class="neck_dof" ctrlrange="-0.820305 0.820305"/>
    <position name="neck_tilt" joint="neck_tilt" class="neck_dof" ctrlrange="-0.558505 0.383972"/>
    <position name="neck_roll" joint="neck_roll" class="neck_dof" ctrlrange="-0.383972 0.383972"/>
    <position name="cam_left_pan" joint="cam_left_pan" class="camera_dof" ctrlrange="-0.558505 0.558505"/>
    <position name="cam_left_tilt" joint="cam_left_tilt" class="camera_dof" ctrlrange="-0.296706 0.296706"/>
    <position name="cam_right_pan" joint="cam_right_pan" class="camera_dof" ctrlrange="-0.558505 0.558505"/>
    <position name="cam_right_tilt" joint="cam_right_tilt" class="camera_dof" ctrlrange="-0.296706 0.296706"/>
  </actuator>
</mujoco>
