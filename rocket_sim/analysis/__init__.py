"""Analysis of results against real flights and other tools."""
