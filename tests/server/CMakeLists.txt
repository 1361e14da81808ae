# Server tests (label server).
