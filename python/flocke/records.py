"""flocke.Record: how the server's answers look in Python."""


class Record(dict):
    """A wire message's fields by their proto names (api.proto), as a dict whose keys are
    also attributes: ``brain.head.id`` or ``brain["head"]["id"]``."""

    __slots__ = ()

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(f"no field {name!r}; fields: {', '.join(self)}") from None

    def __dir__(self):
        return list(self)
