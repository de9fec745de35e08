# The repository stands on its own: no pointers outside it, every cited
# section of docs/model.md exists, LICENSE/CITATION/CHANGELOG agree with VERSION.
add_test(NAME repository.stands_alone
  COMMAND /usr/bin/python3 "${PROJECT_SOURCE_DIR}/scripts/check_repository.py" "${PROJECT_SOURCE_DIR}")
# One name per quantity (docs/names.md): each field list entry's member is spelt like its key, each signal and log.csv column read from a member like that member.
add_test(NAME repository.field_names
  COMMAND /usr/bin/python3 "${PROJECT_SOURCE_DIR}/scripts/check_field_names.py" "${PROJECT_SOURCE_DIR}")
