# Checks of the deployment files that run in the test suite (label `unit`): the Prometheus
# configuration and rules are valid (`promtool check`), the alerts fire as their unit tests
# say (`promtool test rules`), and the Grafana dashboard queries only series that exist.
# promtool comes with Debian's `prometheus` package, which scripts/setup.sh installs.
find_program(SCAT_PROMTOOL promtool)
find_program(SCAT_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
set(prom ${CMAKE_CURRENT_SOURCE_DIR}/prometheus)
set(deploy_tests)
if(SCAT_PROMTOOL)
  add_test(NAME deploy_prometheus_config COMMAND ${SCAT_PROMTOOL} check config ${prom}/prometheus.yml)
  add_test(NAME deploy_prometheus_rules_check COMMAND ${SCAT_PROMTOOL} check rules ${prom}/rules/scatdepth.yml)
  add_test(NAME deploy_prometheus_rules_test COMMAND ${SCAT_PROMTOOL} test rules ${prom}/tests/scatdepth_test.yml)
  list(APPEND deploy_tests deploy_prometheus_config deploy_prometheus_rules_check deploy_prometheus_rules_test)
else()
  message(WARNING "promtool not found (Debian package prometheus): the Prometheus rule tests are not registered")
endif()
if(SCAT_PYTHON3)
  add_test(NAME deploy_grafana_dashboard
           COMMAND ${SCAT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_dashboard.py ${PROJECT_SOURCE_DIR})
  list(APPEND deploy_tests deploy_grafana_dashboard)
endif()
if(deploy_tests)
  set_tests_properties(${deploy_tests} PROPERTIES LABELS unit)
endif()
if(SCAT_PYTHON3)
  add_test(NAME deploy_dockerfile COMMAND ${SCAT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_dockerfile.py
           ${PROJECT_SOURCE_DIR})
  set_tests_properties(deploy_dockerfile PROPERTIES LABELS unit)
endif()
# The Kubernetes manifests (deploy/k8s): every overlay rendered with `kubectl kustomize` and
# checked against the server's sources (check_k8s.py), and, where the npm packages are
# installed (deploy/k8s/validate-schemas.sh --install), against the Kubernetes schemas. Both
# exit 77 (skipped) when their tools are missing; neither needs a cluster or the network.
if(SCAT_PYTHON3)
  add_test(NAME deploy_k8s COMMAND ${SCAT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_k8s.py ${PROJECT_SOURCE_DIR})
  set_tests_properties(deploy_k8s PROPERTIES LABELS unit SKIP_RETURN_CODE 77)
endif()
find_program(SCAT_BASH bash)
if(SCAT_BASH)
  add_test(NAME deploy_k8s_schemas COMMAND ${SCAT_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/k8s/validate-schemas.sh)
  set_tests_properties(deploy_k8s_schemas PROPERTIES LABELS unit SKIP_RETURN_CODE 77)
endif()
