int tiro_tests_placeholder;
