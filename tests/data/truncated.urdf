<?xml version="1.0"?>
<!-- Bad input for tests/test_errors.py: the file ends in the middle of the satellite link. -->
<robot name="truncated">
  <link name="satellite">
    <inertial>
      <mass value="60.15"/>
