"""Output: files written atomically (`files`), the JSON documents (`documents`), the terminal's tables and
progress bars (`tables`), the JUnit report (`junit`) and OMPL benchmark logs (`ompl_log`)."""
