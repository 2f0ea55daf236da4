<?xml version="1.0"?>
<!-- Bad input for tests/test_errors.py: well-formed XML whose root element is not <robot>. -->
<sdf version="1.6">
  <model name="satellite"/>
</sdf>
