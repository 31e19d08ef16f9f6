#pragma once
// The map, the robot's memory of the objects around it (Sect. 8.2, Fig. 9).
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "avsa/robot/frames.hpp"
#include "avsa/robot/types.hpp"

namespace avsa::attention {

/// One object of the map (Fig. 9).
struct MapObject {
  std::string name;
  int key = 0;
  Eigen::Vector3d center_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d anchor_world = Eigen::Vector3d::Zero();       ///< centre when it last moved
  Eigen::Matrix3d center_covariance = Eigen::Matrix3d::Zero();  ///< of center_world, m^2
  Eigen::Matrix3d anchor_covariance = Eigen::Matrix3d::Zero();  ///< of anchor_world, m^2
  bool localised_by_vision = false;
  double azimuth_deg = 0.0;  ///< report-frame direction of the centre (or of the sound)
  double elevation_deg = 0.0;
  robot::Timestamp t_recognised = 0.0;    ///< first recognised
  robot::Timestamp t_last_centre = -1.0;  ///< last time it was the centre of attention (-1: never)
  robot::Timestamp t_updated = 0.0;       ///< last update (salience reference)
  double salience = 0.0;                  ///< strong / medium at the last update
  robot::Timestamp centre_since = -1.0;   ///< centre of attention continuously since
  /// Time as the centre accumulated before centre_since since the last update that drew
  /// attention: habituation is kept when the focus moves away and reset by a new stimulus.
  double habituation_s = 0.0;
  struct Vision {
    robot::Timestamp t = 0.0;
    robot::AttentionAngles local;
    std::vector<cv::Point2d> corners_left;
    std::vector<cv::Point2d> corners_right;
  };
  struct Audio {
    robot::Timestamp t = 0.0;  ///< the last onset
    double azimuth_deg = 0.0;
    bool playing = false;
    robot::Timestamp t_offset = -1.0;  ///< the last offset (-1: none yet)
    bool broadband = false;            ///< the last onset was a sound without pitch
  };
  std::optional<Vision> vision;
  std::optional<Audio> audio;
};

struct AttentionMap {
  robot::AttentionAngles focus;  ///< global attention H_alpha, V_alpha (report frame, deg)
  std::optional<int> focus_key;
  std::vector<MapObject> objects;
  [[nodiscard]] const MapObject* find(const std::string& name) const;
  [[nodiscard]] const MapObject* byKey(int key) const;
};

}  // namespace avsa::attention
