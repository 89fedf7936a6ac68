"""One node per module; each has a ``main()`` registered as a console entry point."""
