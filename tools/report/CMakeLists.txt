# Flight report from a bag: decodes with the IDL reflection, plots with gnuplot
# (gnuplot-nox, run as a child process), writes PNGs and one report.html.
if(TARGET ironflight_bag)
  ironflight_add_library(report
    SOURCES src/flight_report.cpp
    PUBLIC_LIBS ironflight_bag ironflight_framework_core)

  if(TARGET ironflight_idl)
    ironflight_add_test(test_report
      SOURCES test/test_report.cpp
      LIBS ironflight_report ironflight_idl
      LABEL fast)
  endif()
endif()
