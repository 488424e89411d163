# The one version of the project: project(VERSION) in the top-level CMakeLists.txt, with the git
# commit where the source is a git checkout. It is computed at configure time and used by ivpf-fw
# --version (firmware/version.hpp) and by the Debian package (cmake/Packaging.cmake).
#
#   HEAD tagged v<VERSION>:  <VERSION>                      e.g. 0.1.0
#   other commits:           <VERSION>+git<N>.<hash>        e.g. 0.1.0+git142.4f3472e
#   no git:                  <VERSION>
# N is the number of commits reachable from HEAD, so later snapshots of one VERSION sort later
# for dpkg. -DIVPF_PACKAGE_VERSION=... overrides it (a reproducible or release build).
set(IVPF_PACKAGE_VERSION "" CACHE STRING "Version of ivpf-fw and its package (empty: from project() and git)")
set(_ivpf_version ${PROJECT_VERSION})
if(IVPF_PACKAGE_VERSION)
  set(_ivpf_version ${IVPF_PACKAGE_VERSION})
else()
  find_package(Git QUIET)
  if(GIT_FOUND)
    execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=7 HEAD
                    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE _ivpf_hash
                    RESULT_VARIABLE _ivpf_rc OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    if(_ivpf_rc EQUAL 0)
      execute_process(COMMAND ${GIT_EXECUTABLE} describe --tags --exact-match --match "v${PROJECT_VERSION}" HEAD
                      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} RESULT_VARIABLE _ivpf_tagged
                      OUTPUT_QUIET ERROR_QUIET)
      if(NOT _ivpf_tagged EQUAL 0)
        execute_process(COMMAND ${GIT_EXECUTABLE} rev-list --count HEAD
                        WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE _ivpf_count
                        OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
        set(_ivpf_version "${PROJECT_VERSION}+git${_ivpf_count}.${_ivpf_hash}")
      endif()
    endif()
  endif()
endif()
set(IVPF_VERSION_STRING ${_ivpf_version})
message(STATUS "ivpf version ${IVPF_VERSION_STRING}")
