"""RC+ Remote Ethernet server: the emulator as a virtual controller over TCP."""
