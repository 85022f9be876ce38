# The documentation site (Sphinx + MyST + furo, which scripts/setup.sh installs), into build/site:
# warnings are errors (-W), internal references are checked (-n), a page in no toctree is a
# warning. It runs the built shoal (the command-line reference) and imports build/python (the
# Python reference), so it follows them.
set(shoal_docs_env PYTHONPATH=${PROJECT_BINARY_DIR}/python SHOAL_EXECUTABLE=$<TARGET_FILE:shoal>
    SHOAL_PYTHONPATH=${PROJECT_BINARY_DIR}/python PYTHONDONTWRITEBYTECODE=1 MPLBACKEND=Agg)
# -E: every page read afresh (the reference pages change with the built shoal, not their text).
set(shoal_docs_command ${SHOAL_PYTHON} -m sphinx -W -n --keep-going -q -E -b html
    -d ${PROJECT_BINARY_DIR}/site-doctrees ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/site)
add_custom_target(docs
  COMMAND ${CMAKE_COMMAND} -E env ${shoal_docs_env} ${shoal_docs_command}
  COMMENT "docs: the site into ${PROJECT_BINARY_DIR}/site"
  DEPENDS shoal shoal_python VERBATIM)

if(SHOAL_ENABLE_TESTS)
  add_test(NAME docs COMMAND ${CMAKE_COMMAND} -E env ${shoal_docs_env} ${shoal_docs_command})
  # Every command of the README's quick start and of the tutorials, run as the pages show them;
  # and the file formats page against the files.
  add_test(NAME docs.tutorials COMMAND ${SHOAL_PYTHON} -m pytest -q -p no:cacheprovider
           ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_tutorials.py)
  add_test(NAME docs.formats COMMAND ${SHOAL_PYTHON} -m pytest -q -p no:cacheprovider
           ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_formats.py)
  set_tests_properties(docs docs.tutorials docs.formats PROPERTIES
    ENVIRONMENT "SHOAL_BUILD=${PROJECT_BINARY_DIR};SHOAL_EXECUTABLE=$<TARGET_FILE:shoal>;SHOAL_PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg;OMP_PROC_BIND=false"
    LABELS docs TIMEOUT 900)
endif()
