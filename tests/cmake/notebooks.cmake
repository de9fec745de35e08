# The example notebooks (examples/*.ipynb) executed top to bottom with nbconvert
# on shortened runs, from a scratch folder outside the source tree and without
# DCSERVO_SOURCE_DIR (the notebooks find their scenarios with dcservo.data_path);
# a failing cell fails the test. Needs python3-nbconvert and python3-ipykernel
# (scripts/install-deps.sh).
if(TARGET dcservo_python)
  file(GLOB DCSERVO_NOTEBOOKS CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/examples/*.ipynb")
  foreach(nb IN LISTS DCSERVO_NOTEBOOKS)
    get_filename_component(name "${nb}" NAME_WE)
    # nbconvert runs the kernel in the notebook's folder: a copy outside the source tree.
    configure_file("${nb}" "${CMAKE_CURRENT_BINARY_DIR}/notebooks/input/${name}.ipynb" COPYONLY)
    add_test(NAME notebook.${name}
      COMMAND ${DCSERVO_PYTHON_EXECUTABLE} -m nbconvert --to notebook --execute --ExecutePreprocessor.timeout=300
              --output-dir "${CMAKE_CURRENT_BINARY_DIR}/notebooks" --output "${name}"
              "${CMAKE_CURRENT_BINARY_DIR}/notebooks/input/${name}.ipynb"
      WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/notebooks/input")
    set_tests_properties(notebook.${name} PROPERTIES
      ENVIRONMENT "PYTHONPATH=${DCSERVO_PYTHON_BUILD_DIR};PYTHONDONTWRITEBYTECODE=1;DCSERVO_NOTEBOOK_DURATION_S=0.5;MPLBACKEND=Agg"
      TIMEOUT 600
      LABELS python)
  endforeach()
endif()
