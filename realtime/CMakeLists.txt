# realtime
