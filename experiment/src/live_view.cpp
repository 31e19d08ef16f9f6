#include "avsa/experiment/live_view.hpp"

#include <xcb/xcb.h>

#include <cstdlib>
#include <memory>

#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>

#include "avsa/common/error.hpp"

namespace avsa::experiment {

LiveView::LiveView(std::string title) : title_(std::move(title)) {
  const char* display = std::getenv("DISPLAY");
  if (display == nullptr || *display == '\0')
    throw Error(
        "the live view needs an X display and DISPLAY is not set; run under an X server (e.g. "
        "`xvfb-run -a ...`) or without the view");
  // OpenCV's Qt backend aborts the process when it cannot reach the display: ask first, the way
  // Qt will (an X connection with its authorisation).
  const std::unique_ptr<xcb_connection_t, decltype(&xcb_disconnect)> connection(
      xcb_connect(display, nullptr), &xcb_disconnect);
  if (xcb_connection_has_error(connection.get()) != 0)
    throw Error(std::string("the live view cannot connect to the X display '") + display +
                "' (DISPLAY); start the X server or run without the view");
  try {
    cv::namedWindow(title_, cv::WINDOW_AUTOSIZE | cv::WINDOW_GUI_NORMAL);
  } catch (const cv::Exception& e) {
    throw Error(std::string("the live view cannot open a window on display ") + display + ": " +
                e.what());
  }
}

LiveView::~LiveView() {
  try {
    cv::destroyWindow(title_);
    cv::waitKey(1);
  } catch (const cv::Exception&) {  // the display went away first: nothing to close
  }
}

void LiveView::show(const cv::Mat& rgb) {
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  cv::imshow(title_, bgr);
  cv::waitKey(1);
}

bool LiveView::open() const {
  try {
    return cv::getWindowProperty(title_, cv::WND_PROP_VISIBLE) >= 0.0;
  } catch (const cv::Exception&) {
    return false;
  }
}

int LiveView::waitKey(int ms) {
  return cv::waitKey(ms);
}

}  // namespace avsa::experiment
