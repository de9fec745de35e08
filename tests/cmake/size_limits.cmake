# No class over 300 lines, no function over 120 lines in include/, src/ and python/
# (scripts/check_sizes.py, with universal-ctags).
find_program(DCSERVO_CTAGS ctags)
if(DCSERVO_CTAGS)
  add_test(NAME SizeLimits.ClassesAndFunctions
           COMMAND /usr/bin/python3 "${PROJECT_SOURCE_DIR}/scripts/check_sizes.py" "${PROJECT_SOURCE_DIR}")
endif()
