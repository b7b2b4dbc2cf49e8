"""tdcflc.sim"""
