//! The binary encoding of the engine's generic state (bincode 2): each
//! field in declaration order, exactly as `#[derive(Encode, Decode)]` would
//! write it, for a type with a dimension parameter (which the derive does
//! not take with its default).

/// `Encode`, `Decode` and `BorrowDecode` for `$name<D>`, field by field.
macro_rules! codec {
    ($name:ident { $($field:ident: $ty:ty),* $(,)? }) => {
        impl<D: $crate::dim::Dim> ::bincode::Encode for $name<D> {
            fn encode<E: ::bincode::enc::Encoder>(
                &self,
                encoder: &mut E,
            ) -> Result<(), ::bincode::error::EncodeError> {
                $(::bincode::Encode::encode(&self.$field, encoder)?;)*
                Ok(())
            }
        }
        impl<C, D: $crate::dim::Dim> ::bincode::Decode<C> for $name<D>
        where
            $($ty: ::bincode::Decode<C>,)*
        {
            fn decode<X: ::bincode::de::Decoder<Context = C>>(
                decoder: &mut X,
            ) -> Result<Self, ::bincode::error::DecodeError> {
                Ok($name {
                    $($field: ::bincode::Decode::decode(decoder)?,)*
                })
            }
        }
        impl<'de, C, D: $crate::dim::Dim> ::bincode::BorrowDecode<'de, C> for $name<D>
        where
            $($ty: ::bincode::Decode<C>,)*
        {
            fn borrow_decode<X: ::bincode::de::BorrowDecoder<'de, Context = C>>(
                decoder: &mut X,
            ) -> Result<Self, ::bincode::error::DecodeError> {
                ::bincode::Decode::decode(decoder)
            }
        }
    };
}

pub(crate) use codec;
