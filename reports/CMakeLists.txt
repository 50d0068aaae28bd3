s2g_module(reports
  SOURCES src/image.cc src/render.cc src/html_report.cc
  PUBLIC_DEPS s2g::core Eigen3::Eigen
  PRIVATE_DEPS PkgConfig::OSMESA PNG::PNG)
