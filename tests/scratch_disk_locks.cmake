# Read by ctest after the GoogleTest discovery (TEST_INCLUDE_FILES). The tests that hold 130-220 MB
# of sessions in the temporary directory take turns (with python_pytest), so that `ctest -j2`
# needs about 250 MB there at once, not 400 (a CI run once failed "disk full?").
set_tests_properties(
  Datasets.BoreasSequenceIsDetectedRunRadarOnlyAndScored
  Datasets.OxfordSequenceIsDetectedRunRadarOnlyAndScored
  Rosbag.SimulatedSessionStreamedAsFolderAndAsMcapGivesBitIdenticalTrajectories
  PROPERTIES RESOURCE_LOCK scratch_disk)
