"""The shipped data folders (links to the repository's scenarios/ and sumo_nets/; copies in a wheel)."""
