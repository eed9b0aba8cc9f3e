# The reports' plotting helpers (gnuplot-nox run as a child process, PNGs,
# base64 images for self-contained HTML pages); no DDS.
ironflight_add_library(plot
  SOURCES src/gnuplot.cpp
  PUBLIC_LIBS ironflight_config)

# Flight report from a bag: decodes with the IDL reflection, plots with gnuplot
# (gnuplot-nox, run as a child process), writes PNGs and one report.html.
if(TARGET ironflight_bag)
  ironflight_add_library(report
    SOURCES src/flight_report.cpp
    PUBLIC_LIBS ironflight_bag ironflight_framework_core ironflight_plot)

  if(TARGET ironflight_idl)
    ironflight_add_test(test_report
      SOURCES test/test_report.cpp
      LIBS ironflight_report ironflight_idl
      LABEL fast)
  endif()
endif()

# Campaign report (issue 24) from a campaign directory: statistics, worst
# samples with their replay commands, histograms and scatter plots; no DDS.
if(TARGET ironflight_campaign)
  ironflight_add_library(campaign_report
    SOURCES src/campaign_report.cpp
    PUBLIC_LIBS ironflight_campaign ironflight_plot ironflight_config)

  ironflight_add_test(test_campaign_report
    SOURCES test/test_campaign_report.cpp
    LIBS ironflight_campaign_report
    LABEL fast)
endif()
