# The dashboard (server/web, compiled into flocke-server) in a real headless Chromium:
# test_dashboard.py builds a world with the real server, CLI and robot (flocke_fixture.py)
# and drives the pages with Selenium. Label: web. Needs chromium, chromium-driver and
# python3-selenium (deploy/install-deps.sh) and runs with Debian's /usr/bin/python3 (where
# python3-selenium lives); without them the test fails and says so. Serial: the live
# latency test wants the machine's two cores to itself.
add_test(NAME web.dashboard
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_dashboard.py
                 --server-bin $<TARGET_FILE:flocke-server> --cli-bin $<TARGET_FILE:flocke>
                 --robot-bin $<TARGET_FILE:flocke-robot>)
set_tests_properties(web.dashboard PROPERTIES LABELS web TIMEOUT 600 RUN_SERIAL TRUE)
